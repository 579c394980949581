# Sourced by the bench scripts (allocation_study.sh, rate_levers_study.sh, acl_compare.sh):
# cutting real BVH clips into the shorter or sparser clips the studies compare on.

# BVH motion cut to stdout: every STEP-th frame of frames [FROM, TO) (TO past the end: to the
# end), frame time x STEP (the Frame Time line kept as it is when STEP is 1).
bvh_cut() {  # file step from to
  awk -v st="$2" -v from="$3" -v to="$4" 'BEGIN{m=0} /^Frames:/{next} /^Frame Time:/{ft=$3; ftline=$0; next}
       m==0 && /^MOTION/{m=1; print; next}
       m==0{print; next}
       {f[n++]=$0}
       END{if (to > n) to = n; k=0; for(i=from;i<to;i+=st) k++; print "Frames: " k;
           if (st == 1) print ftline; else printf "Frame Time: %.8f\n", ft*st;
           for(i=from;i<to;i+=st) print f[i]}' "$1"
}

# The frame count of a BVH file's MOTION section.
bvh_frames() { awk '/^Frames:/{print $2; exit}' "$1"; }

# Every 4th frame (120 -> 30 fps).
bvh_decimate() { bvh_cut "$1" 4 0 2147483647; }

# The second half of the frames (a held-out clip when the first half tuned something).
bvh_second_half() { local n; n=$(bvh_frames "$1"); bvh_cut "$1" 1 $((n / 2)) "$n"; }

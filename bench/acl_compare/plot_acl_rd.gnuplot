# Rate–distortion of ACL and bonestream on the same axes (issue 15, item 4).
# Input: bench/acl_rd.tsv from bench/acl_compare.sh (columns: clip codec param kbps max_err
# err_pct_height). Usage:
#   gnuplot -e "data='bench/acl_rd.tsv'; out='bench/acl_rd_plot.png'" bench/acl_compare/plot_acl_rd.gnuplot
if (!exists("data")) data = 'bench/acl_rd.tsv'
if (!exists("out")) out = 'bench/acl_rd_plot.png'
set terminal pngcairo size 1200,520 font "DejaVu Sans,10"
set output out
set datafile separator "\t"
set key top right
set grid
set logscale y
set xlabel "bit rate (kbit/s, whole file)"
set ylabel "max world joint error (model units; SPEC.md §7.2, End Sites included)"
sel(c, k) = (strcol(1) eq c && strcol(2) eq k)
set multiplot layout 1,2 title "ACL (default settings, precision varied) vs bonestream (--max-error = ACL's error at each point)"
set title "CMU 01_01, 120 fps" noenhanced
plot data using (sel("01_01 120fps", "ACL") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 5 title "ACL", \
     data using (sel("01_01 120fps", "bonestream") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 7 title "bonestream (FBA coder, slerp)", \
     data using (sel("01_01 120fps", "bonestream fast") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 9 title "bonestream fast profile (rANS, linear)"
set title "CMU 01_01 decimated to 30 fps" noenhanced
plot data using (sel("01_01 30fps", "ACL") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 5 title "ACL", \
     data using (sel("01_01 30fps", "bonestream") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 7 title "bonestream (FBA coder, slerp)", \
     data using (sel("01_01 30fps", "bonestream fast") ? $4 : NaN):5 every ::1 with linespoints lw 2 pt 9 title "bonestream fast profile (rANS, linear)"
unset multiplot

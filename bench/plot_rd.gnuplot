# Rate-distortion plot of the two BBA coding modes (like the paper's Fig. 11).
# Input: bench/rd_study.tsv written by bench/rd_study.sh (columns: clip mode q stream_kbps max_err
# mean_err err_pct_height mse frames fps bytes file_kbps). Usage:
#   gnuplot -e "data='bench/rd_study.tsv'; out='bench/rd_plot.png'; clip='01_01'" bench/plot_rd.gnuplot
if (!exists("data")) data = 'bench/rd_study.tsv'
if (!exists("out")) out = 'bench/rd_plot.png'
if (!exists("clip")) clip = ''
set terminal pngcairo size 1200,520 font "DejaVu Sans,10"
set output out
set datafile separator "\t"
set key top right
set grid
set logscale y
set xlabel "stream bit rate (kbit/s, access units only)"
# rows of one mode (and clip, when given); others become NaN and are skipped
sel(m) = (strcol(2) eq m && (clip eq '' || strcol(1) eq clip))
set multiplot layout 1,2 title sprintf("bonestream BBA: distortion vs bit rate, predictive and DCT modes%s", clip eq '' ? '' : ' (' . clip . ')')
set ylabel "MSE over parameter vectors (paper eq. 5)"
plot data using (sel("predictive") ? $4 : NaN):8 every ::1 with linespoints lw 2 pt 7 title "predictive", \
     data using (sel("dct") ? $4 : NaN):8 every ::1 with linespoints lw 2 pt 5 title "DCT", \
     data using (sel("predictive") ? $4 : NaN):8:(sprintf("Q%d", $3)) every ::1 with labels offset -1.5,0.8 font ",8" tc rgb "#9400d3" notitle, \
     data using (sel("dct") ? $4 : NaN):8:(sprintf("Q%d", $3)) every ::1 with labels offset 1.5,-0.8 font ",8" tc rgb "#009e73" notitle
set ylabel "max joint error (% of skeleton height)"
plot data using (sel("predictive") ? $4 : NaN):7 every ::1 with linespoints lw 2 pt 7 title "predictive", \
     data using (sel("dct") ? $4 : NaN):7 every ::1 with linespoints lw 2 pt 5 title "DCT"
unset multiplot

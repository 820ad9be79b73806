# Draws best100_boxplot.png and best100_boxplot.svg. Rerun with: gnuplot best100_boxplot.gp
do for [format in "png svg"] {
  if (format eq "png") {
    set terminal pngcairo size 1600,1100 enhanced font "DejaVu Sans,12" background rgb "white"
  } else {
    set terminal svg size 1600,1100 dynamic enhanced font "DejaVu Sans,12" background rgb "white"
  }
  set output "best100_boxplot.".format
  set datafile missing NaN
  set multiplot layout 1,1 title "Best 100-episode average per run (box: median and IQR, whiskers: 1.5 IQR)\n" font ",14"
  set grid ytics
  set ylabel "best 100-episode average return"
  unset key
  set style boxplot outliers pointtype 7
  set boxwidth 0.5
  set style fill solid 0.3 border -1
  set offsets 0, 0, graph 0.04, graph 0.04
  set title "LunarLander-v2"
  set key below
  set xtics ("ngdqn-cg" 1, "dqn-target" 2)
  set xrange [0.4:2.6]
  plot \
    'best100_boxplot.dat' index 0 using (1):2 with boxplot lc rgb "#ff7f0e" notitle, \
    'best100_boxplot.dat' index 1 using (2):2 with boxplot lc rgb "#d62728" notitle, \
    'best100_boxplot.dat' index 0 using (1+0.15):2 with points pt 6 ps 1.2 lc rgb "#40ff7f0e" notitle, \
    'best100_boxplot.dat' index 1 using (2+0.15):2 with points pt 6 ps 1.2 lc rgb "#40d62728" notitle, \
    'best100_paper.dat' index 0 using (1-0.33):1:2:3 with yerrorbars pt 13 ps 1.6 lw 1.5 lc rgb "black" title "paper (median and spread, ngdqn.md §7)", \
    'best100_paper.dat' index 1 using (2-0.33):1:2:3 with yerrorbars pt 13 ps 1.6 lw 1.5 lc rgb "black" notitle
  set xrange [*:*]
  unset multiplot
  set output
}

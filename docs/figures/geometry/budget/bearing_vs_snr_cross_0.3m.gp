set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'bearing_vs_snr_cross_0.3m.png'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'rms bearing error (deg)'
set grid
set key outside right top
set logscale y
set format y '10^{%L}'
set title "Bearing error vs SNR, cross 0.3m (budget; first target; MC: Monte Carlo through the real chain)"
plot 'bearing_vs_snr_cross_0.3m.dat' index 0 using 1:2 with lines lw 2 lc rgb '#0072b2' title 'lfm 10-40kHz', \
     'bearing_vs_snr_cross_0.3m.dat' index 1 using 1:2 with linespoints dt 2 lw 1.5 pt 7 ps 0.8 lc rgb '#0072b2' title 'lfm 10-40kHz (MC)'

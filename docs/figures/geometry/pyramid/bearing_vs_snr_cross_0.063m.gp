set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'bearing_vs_snr_cross_0.063m.png'
set title 'Bearing error vs SNR, cross 0.063m (receiver noise; first target; MC: Monte Carlo through the real chain)'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'rms bearing error (deg)'
set grid
set key outside right top
set logscale y
plot 'bearing_vs_snr_cross_0.063m.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz', \
     'bearing_vs_snr_cross_0.063m.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz (MC)'

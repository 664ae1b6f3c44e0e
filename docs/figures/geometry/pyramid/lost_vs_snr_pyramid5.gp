set terminal pngcairo size 900,640 enhanced font 'sans,11'
set output 'lost_vs_snr_pyramid5.png'
set title 'Fixes lost (ambiguous) or wrong vs SNR, pyramid5 (front end''s decision margin)'
set xlabel 'post-matched-filter SNR per element (dB)'
set ylabel 'P(ambiguous or wrong)'
set grid
set key outside right top
set logscale y
plot 'lost_vs_snr_pyramid5.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz', \
     'lost_vs_snr_pyramid5.dat' index 1 using 1:2 with linespoints pt 7 ps 0.6 title 'lfm 20-24kHz (MC)'

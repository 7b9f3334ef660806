0%YAML:1.0
---
colour_mixing: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 7.9998671541799327e-01, 2.1999020648256712e-01,
       2.9975083685143053e-02, 1.7997580970299693e-01, 1.,
       2.0002428298013342e-01, 2.9988182900889299e-02,
       2.4997183977558327e-01, 7.4995963649676312e-01 ]
colour_black: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.1481949591380960e+01, 1.1475065649004835e+01,
       1.1474501190271678e+01 ]
pixels: 81494
periodic_phase_error_before_rad: 2.4464972209581504e-01
periodic_phase_error_after_rad: 1.1413735136574345e-03

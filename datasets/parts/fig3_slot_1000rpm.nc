; drivecal part program: the seed paper's Fig. 3c test cut, full-immersion slot at 1000 rev/min
; stock  X0 Y0 Z-30 .. X120 Y60 Z0 mm     (drivecal virtual --stock 0,0,-30,120,60,0)
; tool   T1: D20 4-flute 30 deg helix flat end mill (material Al7075-T6)
; cut    axial depth 4 mm, radial depth 20 mm (slot), feed 0.2 mm/tooth:
;        F = f_t * N * n = 0.2 * 4 * 1000 = 800 mm/min
; path   air X-25..X-10, entry X-10..X0 (the engagement grows over one tool radius),
;        full slot X0..X110, exit X110..X120, air X120..X145
N10 G17 G90 G71
N20 T1 M6
N30 S1000 M3
N40 G0 X-25 Y30 Z10
N50 G0 Z-4
N60 G1 X145 F800
N70 G0 Z10
N80 M5
N90 M30

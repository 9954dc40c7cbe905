; drivecal part program: changes of radial immersion, slot -> half immersion -> finishing pass
; stock  X0 Y0 Z-20 .. X100 Y50 Z0 mm     (drivecal virtual --stock 0,0,-20,100,50,0)
; tool   T4: D12 2-flute straight-flute (0 deg helix) flat end mill (material Al7075-T6)
; cut    axial depth 5 mm everywhere, n = 3000 rev/min, f_t = 0.1 mm/tooth: F = 600 mm/min
; passes (all along X through the whole stock, with an air approach and run-out; G0 returns
;        above the stock):
;   N60  slot at Y25, a_e = 12 mm (Y19..31), full immersion
;   N100 half immersion a_e = 6 mm at Y19, material Y13..19 on the -Y side: down (climb) milling
;   N140 half immersion a_e = 6 mm at Y31, material Y31..37 on the +Y side: up (conventional) milling
;   N180 finishing pass a_e = 0.5 mm at Y18.5 (wall Y13 -> Y12.5), down milling
;   N220 finishing pass a_e = 0.5 mm at Y31.5 going -X (wall Y37 -> Y37.5), down milling
N10 G17 G90 G71
N20 T4 M6
N30 S3000 M3
N40 G0 X-15 Y25 Z5
N50 G0 Z-5
N60 G1 X115 F600
N70 G0 Z5
N80 G0 X-15 Y19
N90 G0 Z-5
N100 G1 X115
N110 G0 Z5
N120 G0 X-15 Y31
N130 G0 Z-5
N140 G1 X115
N150 G0 Z5
N160 G0 X-15 Y18.5
N170 G0 Z-5
N180 G1 X115
N190 G0 Z5
N200 G0 X115 Y31.5
N210 G0 Z-5
N220 G1 X-15
N230 G0 Z20
N240 M5
N250 M30

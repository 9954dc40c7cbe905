; drivecal part program: corners, steps in axial depth, interrupted cuts and air-cutting moves
; stock  X0 Y0 Z-25 .. X100 Y80 Z0 mm     (drivecal virtual --stock 0,0,-25,100,80,0)
; tool   T3: D16 4-flute 35 deg helix bull-nose end mill, corner radius 2 mm (material AISI1045)
; speeds n = 3000 rev/min, F = 720 mm/min (f_t = 0.06 mm/tooth)
; A  N60-N110  side milling around the outside, clockwise (down milling), a_p = 6 mm,
;              a_e = 3 mm: tool centre 5 mm outside the faces. Outside corners: (100,80) and
;              (0,0) as G2 arcs about the stock corner (constant engagement), (100,0) as a
;              sharp path corner (exact stop; the engagement drops while the tool wraps round);
;              the last leg runs up past (0,80), where the first one entered, into the air
; B  N140-N180 slot along X at Y40 with steps in axial depth: a_p = 2 mm, ramp over 10 mm to
;              4 mm, ramp to 6 mm; entry at X3 and exit at X97 (after A)
; C  N210-N220 slot along Y at X80, a_p = 3 mm, crossing slot B (6 mm deep there): the
;              engagement drops to zero in the crossing and comes back (interrupted cut);
;              N210/N220 are collinear, so the junction keeps the speed (no exact stop)
; D  N230-N240 feed moves in air above the stock (G1 at Z2), then the retract
N10 G17 G90 G71
N20 T3 M6
N30 S3000 M3
N40 G0 X-20 Y85 Z5
N50 G0 Z-6
N60 G1 X100 F720
N70 G2 X105 Y80 I0 J-5
N80 G1 Y-5
N90 G1 X0
N100 G2 X-5 Y0 I0 J5
N110 G1 Y95
N120 G0 Z5
N130 G0 X-15 Y40
N135 G0 Z-2
N140 G1 X30
N150 G1 X40 Z-4
N160 G1 X60
N170 G1 X70 Z-6
N180 G1 X115
N190 G0 Z5
N200 G0 X80 Y-15
N205 G0 Z-3
N210 G1 Y20
N220 G1 Y95
N230 G1 Z2
N240 G1 X20 Y40
N250 G0 Z50
N260 M5
N270 M30

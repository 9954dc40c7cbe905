; drivecal part program: adaptive feed control scenario, steps in axial AND radial engagement
; stock  X0 Y0 Z-30 .. X100 Y60 Z0 mm     (drivecal virtual --stock 0,0,-30,100,60,0)
; tool   T1: D20 4-flute 30 deg helix flat end mill (material Al7075-T6)
; speeds n = 2000 rev/min, F = 800 mm/min (f_t = 0.1 mm/tooth)
; stable: every cut stays below half the Altintas-Budak lobe floor of virtual-tnc's default
;        tool-tip mode with the coefficients 15 % high (tests/afc/parts_stability_test.cpp)
; A  N60-N110  side milling the face Y60 along +X, tool centre on the face line (a_e = 10 mm,
;              half immersion, down milling) with steps in axial depth: a_p = 2 mm, a 5 mm ramp
;              to 5 mm, a 5 mm ramp back to 3 mm; exit at X110 into the air
; -  N120-N160 air: retract, rapid to the other side, G1 feed moves in air outside the stock
; B  N170-N210 side milling the face Y0 along -X at a_p = 3 mm (down milling) with steps in
;              radial depth: a_e = 5 mm, a diagonal over 15 mm to a_e = 12 mm, a diagonal
;              over 15 mm back to a_e = 6 mm; exit at X-10 into the air
N10 G17 G90 G71
N20 T1 M6
N30 S2000 M3
N40 G0 X-20 Y60 Z5
N50 G0 Z-2
N60 G1 X35 F800
N70 G1 X40 Z-5
N80 G1 X65
N90 G1 X70 Z-3
N100 G1 X110
N110 G1 X120
N120 G0 Z5
N130 G0 X125 Y-5
N140 G0 Z-3
N150 G1 X120 Y-15
N160 G1 X112 Y-5
N170 G1 X75
N180 G1 X60 Y2
N190 G1 X40
N200 G1 X25 Y-4
N210 G1 X-20
N220 G0 Z50
N230 M5
N240 M30

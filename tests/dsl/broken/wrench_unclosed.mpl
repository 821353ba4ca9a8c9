Fx := 100*cos(f:
Fz := 900:

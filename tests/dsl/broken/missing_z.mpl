p := 0:
t := 5*Pi/180:
x := 3*sin(2*Pi*T):
y := 3*cos(2*Pi*T):

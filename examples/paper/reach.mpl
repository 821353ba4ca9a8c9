# The circle of SPEC §6.2 (radius 3, psi = 0, theta = 5 degrees) with the platform
# rising smoothly from z = 56 to z = 59 at T = 0.5 and back: z = 56 + 3 sin(pi T)^10.
# For part of the time the tool path leaves the workspace (see reach.toml).
p:=0:
t:=5*Pi/180:
x:=3*sin(2*Pi*T):
y:=3*cos(2*Pi*T):
z:=56+3*sin(Pi*T)^10:

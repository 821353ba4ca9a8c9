# a tool path that forgets z
p:=0:
t:=0:
x:=3*sin(2*Pi*T):
y:=3*cos(2*Pi*T):

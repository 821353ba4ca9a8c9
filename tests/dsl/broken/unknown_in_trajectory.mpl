x := 3*sin(2*Pi*time):

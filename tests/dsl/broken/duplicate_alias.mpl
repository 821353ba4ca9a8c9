p := 0:
psi := 1:

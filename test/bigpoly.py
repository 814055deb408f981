# test/bigpoly.py N > SCENE.nff -- one convex 'pp' polygon of N vertices
# on the unit circle (test/bigpoly.sh renders N = 100000; test_tess.c
# builds the same text).  Ear clipping was quadratic: 100000 took 28-94 s.
import sys, math
n = int(sys.argv[1])
print("v\nfrom 0 -6 2\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 0.01\nresolution 64 64\nlight 1 -2 3 5 5 5\nf 0.8 0.8 0.8 0.8 0 100000 0 0")
print(f"pp {n}")
for i in range(n):
    a = 2 * math.pi * i / n
    print(f"{math.cos(a):.6f} {math.sin(a):.6f} 1 0 0 1")

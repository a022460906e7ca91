"""The pole-placement accuracy sweep of README.md ("Pole-placement accuracy beyond the
paper") with scipy.signal.place_poles, measured the way coreg measures its own gains
(eigenvalues of the balanced closed loop, greedy nearest matching)."""
import numpy as np, scipy.signal as sg, scipy.linalg as sl
def plant(n, m, g=(5., -10., 8.)):
    q = m + 1; N = 2*n + n*q
    A = np.zeros((N, N)); B = np.zeros((N, n))
    for i in range(n):
        A[i, n+i] = 1; A[n+i, i] = g[0]; A[n+i, n+i] = g[1]; B[n+i, i] = g[2]
        base = 2*n + i*q
        for j in range(m): A[base+j, base+j+1] = 1
        A[base+m, i] = 1
    return A, B
def err(req, ach):
    req = sorted(req, key=lambda z: (z.real, z.imag)); used = [False]*len(ach); w = 0
    for r in req:
        j = min((j for j in range(len(ach)) if not used[j]), key=lambda j: abs(ach[j]-r)); used[j] = True
        w = max(w, abs(ach[j]-r)/abs(r))
    return w
for m in range(1, 13):
    A, B = plant(3, m); P = np.array([-5 - 0.5*i for i in range(3*(m+3))])
    for meth in ["YT", "KNV0"]:
        K = sg.place_poles(A, B, P, method=meth, maxiter=100).gain_matrix
        ach = np.linalg.eigvals(sl.matrix_balance(A - B @ K, permute=False)[0])
        print(m, meth, f"{err(P, ach):.1e} ({ach.real.max():+.2f})")

#!/usr/bin/python3
# A linear membrane-only model of a thin free sphere (steel, h = 10 µm, consistent P1 mass; at
# h/R = 1e-4 the bending adds nothing measurable to modes n <= 11: on the geodesic k = 31 sphere
# this reproduces `shellsound modes` to 0.1 Hz), to try membrane strains before building them
# into modal/shell_energy: "cst" is the code's membrane linearized; "smooth-hoop" is the CST of
# the displacement's part tangent to the sphere plus the normal part's hoop strain w/R from the
# exact curvature, w linear on the triangle, integrated at the edge midpoints (a one-point w̄/R
# leaves mesh-scale radial patterns nearly free: 120 spurious modes at 6.9 kHz). Shift-invert
# eigsh near SHIFT_HZ, then the degree purity of each mode (as sphere_mode_purity.py).
#   /usr/bin/python3 scripts/membrane_probe_modes.py sphere.obj cst|smooth-hoop [SHIFT_HZ [COUNT]]
# About 2-4 minutes for 120 modes of a 20k-triangle sphere.
import sys, time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.special import sph_harm

E,NU,RHO,H=2e11,0.29,7850.0,1e-5
D=E*H/(1-NU*NU)*np.array([[1,NU,0],[NU,1,0],[0,0,(1-NU)/2]])
def read_obj(p):
    v,t=[],[]
    for l in open(p):
        s=l.split()
        if s and s[0]=='v': v.append([float(x) for x in s[1:4]])
        elif s and s[0]=='f': t.append([int(x.split('/')[0])-1 for x in s[1:4]])
    return np.array(v),np.array(t)
def build(V,T,fix):
    R=np.linalg.norm(V,axis=1).mean(); normal=V/np.linalg.norm(V,axis=1)[:,None]
    rows=[];cols=[];vals=[];mv=[]; weight=np.zeros(len(V))
    Mref=np.kron((np.ones((3,3))+np.eye(3))/12,np.eye(3))
    for t in T:
        X=V[t]; e1=X[1]-X[0]; e2=X[2]-X[0]; n=np.cross(e1,e2); A=0.5*np.linalg.norm(n); n/=2*A
        a1=e1/np.linalg.norm(e1); a2=np.cross(n,a1)
        xy=np.array([[(X[i]-X[0])@a1,(X[i]-X[0])@a2] for i in range(3)])
        b=np.array([xy[1,1]-xy[2,1],xy[2,1]-xy[0,1],xy[0,1]-xy[1,1]])/(2*A)
        c=np.array([xy[2,0]-xy[1,0],xy[0,0]-xy[2,0],xy[1,0]-xy[0,0]])/(2*A)
        B=np.zeros((3,9))
        for i in range(3):
            B[0,3*i:3*i+3]=b[i]*a1; B[1,3*i:3*i+3]=c[i]*a2; B[2,3*i:3*i+3]=c[i]*a1+b[i]*a2
        Ke=A*B.T@D@B
        if fix:
            P=np.zeros((9,9))
            for i in range(3):
                nv=normal[t[i]]; P[3*i:3*i+3,3*i:3*i+3]=np.eye(3)-np.outer(nv,nv)
            Ke=np.zeros((9,9))
            for q in range(3):  # edge midpoints: exact for the quadratic integrand
                Nq=np.full(3,0.5); Nq[q]=0.0
                Hh=np.zeros((3,9))
                for i in range(3):
                    Hh[0,3*i:3*i+3]=Hh[1,3*i:3*i+3]=Nq[i]*normal[t[i]]/R
                Bq=B@P+Hh
                Ke+=(A/3)*Bq.T@D@Bq
        dofs=np.array([[3*v+k for k in range(3)] for v in t]).ravel()
        rows+=list(np.repeat(dofs,9)); cols+=list(np.tile(dofs,9)); vals+=list(Ke.ravel()); mv+=list((RHO*H*A*Mref).ravel())
        weight[t]+=A/3
    N3=3*len(V)
    K=sp.csc_matrix((vals,(rows,cols)),shape=(N3,N3)); M=sp.csc_matrix((mv,(rows,cols)),shape=(N3,N3))
    return K,M,normal,weight

path=sys.argv[1]; fix=sys.argv[2]=='smooth-hoop'
if sys.argv[2] not in ('cst','smooth-hoop'): sys.exit('membrane: cst or smooth-hoop')
V,T=read_obj(path); V=V-V.mean(0)
K,M,normal,weight=build(V,T,fix)
sig=(2*np.pi*float(sys.argv[3] if len(sys.argv)>3 else 6900))**2
t0=time.time()
vals,vecs=sla.eigsh(K,k=int(sys.argv[4]) if len(sys.argv)>4 else 120,M=M,sigma=sig,which='LM')
f=np.sqrt(np.abs(vals))/(2*np.pi); o=np.argsort(f); f=f[o]; vecs=vecs[:,o]
print('solve %.0f s, f %.1f..%.1f'%(time.time()-t0,f[0],f[-1]))
theta=np.arccos(np.clip(normal[:,2],-1,1)); phi=np.arctan2(normal[:,1],normal[:,0])
Y=[];deg=[]
for n in range(25):
    for m in range(-n,n+1):
        y=sph_harm(abs(m),n,phi,theta); Y.append(y.real if m==0 else np.sqrt(2)*(y.real if m>0 else y.imag)); deg.append(n)
Y=np.array(Y);deg=np.array(deg); Q=np.linalg.solve(np.linalg.cholesky((Y*weight)@Y.T),Y)
res={}
for i in range(len(f)):
    u=np.sum(vecs[:,i].reshape(-1,3)*normal,1); tot=np.sum(weight*u*u); c=(Q*weight)@u
    E=np.array([np.sum(c[deg==n]**2) for n in range(25)])/tot; n=int(np.argmax(E))
    res.setdefault(n,[]).append((f[i],E[n],1-E.sum()))
for n in sorted(res):
    v=res[n]
    print(f"n={n}: {len(v)} modes, {sum(1 for x in v if x[1]>=0.99)} pure, f {min(x[0] for x in v):.1f}-{max(x[0] for x in v):.1f}, purity {min(x[1] for x in v):.4f}-{max(x[1] for x in v):.4f}, above24 <= {max(x[2] for x in v):.1e}")

#!/usr/bin/env python3
"""Measured reasons for the trackers' ANEES (docs/trackers.md): per slot of trial 0 of
results/consistency/trajectories.csv, the unscented transform's excess in S over the exact
predictive covariance of e(x) (60 x 60 Gauss-Hermite quadrature), and the curvature term the
EKF's E M E^T omits (exact minus linearized), both relative to R; medians over slots.

    python3 results/tracker_diagnostics.py
"""
import csv
import os

import numpy as np
H=50.0
# kappa = G Pt Nt Nr |xi|^2 / (c^2 a_tau^2 sigma_r^2) of the paper scenario [1/m^2]; R = d^4 / kappa.
kappa=10*10*256*1e-6/((299792458.0**2)*(1.2e-7**2)*1e-14)
def e(P,q1,q2):
    return np.stack([np.sqrt(((P-q1)**2).sum(-1)+H*H), np.sqrt(((P-q2)**2).sum(-1)+H*H)],-1)
g,w=np.polynomial.hermite_e.hermegauss(60); w=w/w.sum()
Z=np.array(np.meshgrid(g,g)).reshape(2,-1).T; W=np.outer(w,w).ravel()
def stats(m,M,q1,q2):
    L=np.linalg.cholesky(M)
    # UT on the 4-dim state: position columns of the 4-dim Cholesky = 2-dim Cholesky of the block;
    # the velocity columns leave e unchanged. n + lambda = 4, W0m = 0, W0c = 2, Wi = 1/8.
    pts=[m]+[m+2*L[:,i] for i in range(2)]+[m-2*L[:,i] for i in range(2)]
    wm=np.array([0.5]+[1/8]*4); wc=np.array([2.5]+[1/8]*4)
    Y=e(np.array(pts),q1,q2); yh=wm@Y; D=Y-yh; Sut=(wc[:,None]*D).T@D
    P=m+Z@L.T; Yx=e(P,q1,q2); ye=W@Yx; Dx=Yx-ye; Sex=(W[:,None]*Dx).T@Dx
    d=e(m[None],q1,q2)[0]; J=np.stack([(m-q1)/d[0],(m-q2)/d[1]]); Slin=J@M@J.T
    R=np.diag(d**4/kappa)
    return np.diag(Sut-Sex)/np.diag(R), np.diag(Sex-Slin)/np.diag(R), d, np.diag(R)
rows=list(csv.DictReader(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'consistency', 'trajectories.csv'))))
for scheme in ["static","semi_dynamic_f1","semi_dynamic_f2","maneuverable"]:
  for tr in ["ekf","ukf"]:
    a=[];b=[];dd=[]
    for r in rows:
        if r['scheme']!=scheme or r['tracker']!=tr or int(r['slot'])<2: continue
        f=lambda k: float(r[k])
        m=np.array([f('xpred_m'),f('ypred_m')]); M=np.array([[f('mpp_xx_m2'),f('mpp_xy_m2')],[f('mpp_xy_m2'),f('mpp_yy_m2')]])
        x,y,d,R=stats(m,M,np.array([f('q1x_m'),f('q1y_m')]),np.array([f('q2x_m'),f('q2y_m')]))
        a.append(x);b.append(y);dd.append(d)
    a=np.array(a);b=np.array(b);dd=np.array(dd)
    print(f"{scheme:16s} {tr}: UT excess/R leg1 median {np.median(a[:,0]):.3f} leg2 {np.median(a[:,1]):.3f};  curvature (exact-linear)/R leg1 {np.median(b[:,0]):.3f} leg2 {np.median(b[:,1]):.3f}; d1 median {np.median(dd[:,0]):.0f} m d2 {np.median(dd[:,1]):.0f} m")

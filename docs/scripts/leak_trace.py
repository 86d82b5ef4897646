"""Trace the particles that leak through a membrane, from a run's ParaView files.

Usage: python docs/scripts/leak_trace.py RUN_DIR   (a run made with --vtk N)
Needs numpy and matplotlib. For each leaked particle (cytoplasm outside the
membrane polygon, plasma inside), from four frames before its first leaked
frame: its distance to the membrane in dx (dx = 0.05 here, the contraction's),
its pressure and density, the mean pressure of each kind among its neighbours
within 2h (0.12), and its velocity relative to the nearby nodes.
"""
import sys, glob, numpy as np
from vtp import load
files=sorted(glob.glob(sys.argv[1]+'/vtk/particles_*.vtp'))
from matplotlib.path import Path
def frame(f):
    d,ring=load(f)
    poly=ring['Points'][:,:2]
    return d,poly
def leaked(d,poly):
    P=Path(poly); xy=d['Points'][:,:2]
    inside=P.contains_points(xy)
    cyto=d['kind']==1; pl=d['kind']==0
    return np.where((cyto&~inside)|(pl&inside))[0], inside
last=None
hist=[]
for f in files:
    d,poly=frame(f); L,inside=leaked(d,poly)
    hist.append((f,d,poly,L))
    if len(L): print(f[-10:-4], 'leaked ids', d['id'][L].astype(int)[:10])
# first frame each id appears leaked
first={}
for k,(f,d,poly,L) in enumerate(hist):
    for i in d['id'][L].astype(int):
        first.setdefault(i,k)
def segdist(p,poly):
    a=poly; b=np.roll(poly,-1,axis=0); ab=b-a; t=np.clip(((p-a)*ab).sum(1)/(ab*ab).sum(1),0,1)
    q=a+ab*t[:,None]; dd=np.hypot(*(p-q).T); j=dd.argmin(); return dd[j],j
for i,k0 in sorted(first.items(), key=lambda x:x[1])[:4]:
    print('== id',i,'first leaked frame',k0)
    for k in range(max(0,k0-4),min(len(hist),k0+2)):
        f,d,poly,L=hist[k]
        s=np.where(d['id']==i)[0][0]
        p=d['Points'][s,:2]; dist,j=segdist(p,poly)
        # neighbours within 2h=0.12
        xy=d['Points'][:,:2]; r=np.hypot(*(xy-p).T); nb=(r<0.12)&(r>0)
        kinds=d['kind'][nb].astype(int)
        pm=d['pressure'][nb]; 
        def mean(kk): 
            m=kinds==kk; return (pm[m].mean() if m.any() else float('nan'), m.sum())
        vn=d['velocity'][nb,:2]
        rel=d['velocity'][s,:2]-vn[kinds==2].mean(0) if (kinds==2).any() else [np.nan,np.nan]
        print(f'  fr {k} x=({p[0]:.3f},{p[1]:.3f}) dist to membrane {dist/0.05:.2f}dx seg {j} rmin_node {r[nb][kinds==2].min()/0.05 if (kinds==2).any() else -1:.2f}dx p={d["pressure"][s]:.1f} rho={d["density"][s]:.4f} | p_plasma {mean(0)} p_cyto {mean(1)} p_node {mean(2)} v_rel_nodes {np.round(rel,3)}')

"""Read one of rbc-sph's ParaView files (`vtk/particles_NNNNNN.vtp`), for the
scripts beside this one. Needs numpy."""
import re, numpy as np

def load(f):
    """The particles' arrays and the membrane polylines' arrays (the points the
    rings repeat after the particles), each a dict by name, `Points` included."""
    t = open(f).read()
    arrs = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" format="ascii">\s*(.*?)\s*</DataArray>', t, re.S):
        ty, name, c, body = m.groups(); v = np.array(body.split(), dtype=float); c = int(c)
        arrs[name] = v.reshape(-1, c) if c > 1 else v
    n = int(re.search(r'NumberOfVerts="(\d+)"', t).group(1))
    return {k: v[:n] for k, v in arrs.items()}, {k: v[n:] for k, v in arrs.items()}

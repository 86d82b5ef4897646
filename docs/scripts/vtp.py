"""Read rbc-sph's ParaView files (`particles.pvd` and `vtk/particles_NNNNNN.vtp`),
for the scripts beside this one, and take x offsets to the nearest periodic
image. Needs numpy."""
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


def frames(run):
    """The run's ParaView frames as (time, file relative to the run), in order."""
    pvd = open(run + '/particles.pvd').read()
    return [(float(t), f) for t, f in re.findall(r'timestep="([^"]+)" part="0" file="([^"]+)"', pvd)]


def wrap(dx, length):
    """x offsets taken to the nearest periodic image (within half a box)."""
    return (dx + length / 2) % length - length / 2

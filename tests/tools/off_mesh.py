"""OFF reader shared by the CLI tests' Python checks: (vertices, faces) of a triangle OFF file."""


def off(path):
    t = open(path).read().split()
    assert t[0] == "OFF"
    nv, nf = int(t[1]), int(t[2])
    v = [tuple(map(float, t[4 + 3 * i: 7 + 3 * i])) for i in range(nv)]
    at = 4 + 3 * nv
    f = [tuple(map(int, t[at + 4 * i + 1: at + 4 * i + 4])) for i in range(nf)]
    return v, f

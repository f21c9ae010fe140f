"""An independent computation of the multibounce impulse response H (docs/design.md's measurement
equation, continued to higher orders) for scenes of flat Lambertian quads in front of the relay
wall, by midpoint quadrature over discretised surfaces. It uses none of the renderer's code: numpy
only, elements and their pairwise Lambertian kernels.

The discrete light transport: every surface (hidden quads and the relay wall) is cut into n x n
(wall: m x m) elements, element i at midpoint P_i, unit front normal N_i, area dA_i, albedo rho_i.

    G(x, y)  = max(0, N_x.(y-x)/r) max(0, -N_y.(y-x)/r) / r^2      (r = |y - x|)
    a_i      = (rho_w/pi) G(x_p, P_i) dA_i                          laser spot -> first hidden vertex
    K_ij     = (rho_i/pi) G(P_i, P_j) dA_j                          the BRDF at i, then i -> j
    c_j      = (rho_j/pi) G(P_j, x_c) (rho_w/pi)                    last vertex -> sensor spot

so that order 3 is sum_i a_i c_i, order 4 sum_ij a_i K_ij c_j, order 5 sum_ijk a_i K_ij K_jk c_k
(the middle vertex j of order 5 may be on the wall: hidden, wall, hidden). K is zero within one flat
surface (cos = 0) and wall -> wall, and a_i, c_j are zero on the wall. No visibility term: the
scenes used keep every pair with both cosines positive mutually visible (the caller's job; see
corner_scene). Each path deposits its weight in the bin of its length (laser spot to sensor spot,
no device legs), t in metres, as the renderer's bins: bin b holds [t0 + b dt, t0 + (b+1) dt).

Totals and the first two moments of the path length of every order are exact for the discrete sum
(carried through the matrix products); histograms: order 3 and 4 by enumerating the elements /
pairs, order 5 as a sum over the middle element j of the convolution of the histogram of the legs
before j with the histogram of the legs after it, deposited cloud-in-cell on nodes dt / sub apart
(the error of that step is second order in dt / sub; halving `sub` estimates it).
"""
import numpy as np

INV_PI = 1.0 / np.pi


class Surfaces:
    """Elements of flat quads: `quads` as (origin, u, v, albedo): the quad origin + s u + t v,
    s, t in [0, 1], front normal unit(u x v); plus the relay wall (centre, unit normal, unit
    in-plane axes, size, albedo), m x m elements."""

    def __init__(self, quads, n, wall_size=(2.0, 2.0), wall_albedo=0.8, m=None,
                 wall_center=(0, 0, 0), wall_u=(1, 0, 0), wall_v=(0, 1, 0)):
        P, N, A, R, S = [], [], [], [], []
        g = (np.arange(n) + 0.5) / n
        for k, (o, u, v, rho) in enumerate(quads):
            o, u, v = (np.asarray(x, float) for x in (o, u, v))
            nrm = np.cross(u, v)
            area = np.linalg.norm(nrm)
            s, t = np.meshgrid(g, g, indexing="ij")
            P.append(o + s.reshape(-1, 1) * u + t.reshape(-1, 1) * v)
            N.append(np.tile(nrm / area, (n * n, 1)))
            A.append(np.full(n * n, area / (n * n)))
            R.append(np.full(n * n, float(rho)))
            S.append(np.full(n * n, k))
        self.n_hidden = sum(len(p) for p in P)
        if m:
            wc, wu, wv = (np.asarray(x, float) for x in (wall_center, wall_u, wall_v))
            gm = (np.arange(m) + 0.5) / m - 0.5
            s, t = np.meshgrid(gm * wall_size[0], gm * wall_size[1], indexing="ij")
            P.append(wc + s.reshape(-1, 1) * wu + t.reshape(-1, 1) * wv)
            N.append(np.tile(np.cross(wu, wv), (m * m, 1)))
            A.append(np.full(m * m, wall_size[0] * wall_size[1] / (m * m)))
            R.append(np.full(m * m, float(wall_albedo)))
            S.append(np.full(m * m, -1))
        self.P, self.N, self.A, self.rho, self.surf = (np.concatenate(x) for x in (P, N, A, R, S))
        self.wall = self.surf < 0
        self.rho_w = float(wall_albedo)
        self.wall_normal = np.cross(np.asarray(wall_u, float), np.asarray(wall_v, float))
        self._K = None

    def point_kernel(self, x):
        """G(x, P_i) for a point x on the wall (normal: the wall's) and its distance to every element."""
        d = self.P - np.asarray(x, float)
        r = np.linalg.norm(d, axis=1)
        cx = np.maximum(d @ self.wall_normal / r, 0.0)
        cy = np.maximum(-np.einsum("ij,ij->i", self.N, d) / r, 0.0)
        g = np.where(self.wall, 0.0, cx * cy / r**2)
        return g, r

    def transport(self):
        """K (element to element, BRDF at the sender) and the distance matrix D."""
        if self._K is None:
            P, N = self.P, self.N
            # Without the (N, N, 3) array of differences: r^2 = |P_i|^2 + |P_j|^2 - 2 P_i.P_j (elements
            # are at least a few millimetres apart and within metres of the origin: no cancellation
            # worth a digit), N_i.(P_j - P_i) = N_i.P_j - N_i.P_i.
            pp = np.einsum("ij,ij->i", P, P)
            r = np.sqrt(np.maximum(pp[:, None] + pp[None, :] - 2 * P @ P.T, 0.0))
            same = self.surf[:, None] == self.surf[None, :]  # one flat surface: no transport (also i = j)
            r = np.where(same, 1.0, r)
            npi = np.einsum("ij,ij->i", N, P)
            ci = np.maximum((N @ P.T - npi[:, None]) / r, 0.0)
            cj = np.maximum((P @ N.T - npi[None, :]) / r, 0.0)  # -N_j.(P_j - P_i) = N_j.P_i - N_j.P_j
            G = np.where(same, 0.0, ci * cj / r**2)
            self._K = (self.rho[:, None] * INV_PI) * G * self.A[None, :]
            self._D = r
        return self._K, self._D

    def legs(self, xp, xc):
        gp, dp = self.point_kernel(xp)
        gc, dc = self.point_kernel(xc)
        a = self.rho_w * INV_PI * gp * self.A
        c = self.rho * INV_PI * gc * self.rho_w * INV_PI
        return a, dp, c, dc


def moments(S, xp, xc, orders=(3, 4, 5)):
    """{order: (total, mean path length, rms spread of the path length)} for the laser spot xp and
    the sensor spot xc, exact for the discrete sum."""
    a, dp, c, dc = S.legs(xp, xc)
    K, D = S.transport()
    e, mm, ss = a, a * dp, a * dp**2  # sum of weights, of weight * L, of weight * L^2, per last vertex
    out = {}
    for k in range(3, max(orders) + 1):
        if k > 3:
            e, mm, ss = e @ K, mm @ K + e @ (K * D), ss @ K + 2 * mm @ (K * D) + e @ (K * D**2)
        E = e @ c
        M = (mm + e * dc) @ c
        Q = (ss + 2 * mm * dc + e * dc**2) @ c
        if k in orders:
            mean = M / E if E > 0 else 0.0
            out[k] = (E, mean, np.sqrt(max(Q / E - mean**2, 0.0)) if E > 0 else 0.0)
    return out


def _bin(L, w, t0, dt, nb):
    b = np.floor((L - t0) / dt)
    ok = (b >= 0) & (b < nb)
    return np.bincount(b[ok].astype(np.int64), weights=w[ok], minlength=nb)[:nb]


def _cic(rows, x, w, nrows, ncols):
    """Cloud-in-cell deposit: weight w at the fractional sub-bin position x of row `rows`, split
    linearly between nodes floor(x) and floor(x) + 1 (mass and first moment kept)."""
    i = np.floor(x).astype(np.int64)
    f = x - i
    flat = rows * ncols + i
    out = np.bincount(flat, weights=w * (1 - f), minlength=nrows * ncols)
    out += np.bincount(flat + 1, weights=w * f, minlength=nrows * ncols)
    return out.reshape(nrows, ncols)


def histograms(S, xp, xc, t0, dt, nb, orders=(3, 4, 5), sub=16, chunk=256):
    """{order: H}: the orders binned like the capture (nb bins of dt from t0)."""
    a, dp, c, dc = S.legs(xp, xc)
    out = {}
    if 3 in orders:
        out[3] = _bin(dp + dc, a * c, t0, dt, nb)
    if 4 not in orders and 5 not in orders:
        return out
    K, D = S.transport()
    if 4 in orders:
        W = a[:, None] * K * c[None, :]
        out[4] = _bin((dp[:, None] + D + dc[None, :]).ravel(), W.ravel(), t0, dt, nb)
    if 5 in orders:
        # Sum over the middle vertex j of (legs before j) convolved with (legs after j): each leg
        # histogram deposited cloud-in-cell on nodes h apart, so the convolution's node s holds
        # lengths near s h with second-order error; node s is then spread over [s h - h/2, s h + h/2]
        # and split between the capture's bins by overlap.
        h = dt / sub
        L1 = dp[:, None] + D  # laser spot -> i -> j, [i, j]
        L2 = D + dc[None, :]  # j -> k -> sensor spot, [j, k]
        W1 = a[:, None] * K
        W2 = K * c[None, :]
        n1 = int(np.ceil(L1.max() / h)) + 2
        n2 = int(np.ceil(L2.max() / h)) + 2
        nf = 1 << int(np.ceil(np.log2(n1 + n2)))
        acc = np.zeros(nf // 2 + 1, complex)
        N = len(S.P)
        for j0 in range(0, N, chunk):
            js = np.arange(j0, min(N, j0 + chunk))
            rows = np.repeat(np.arange(len(js)), N)
            u = _cic(rows, (L1[:, js].T / h).ravel(), W1[:, js].T.ravel(), len(js), n1)
            v = _cic(rows, (L2[js, :] / h).ravel(), W2[js, :].ravel(), len(js), n2)
            acc += (np.fft.rfft(u, nf, axis=1) * np.fft.rfft(v, nf, axis=1)).sum(axis=0)
        f = np.fft.irfft(acc, nf)
        lo = np.arange(nf) * h - h / 2
        b = np.floor((lo - t0) / dt)
        frac = np.minimum(1.0, (t0 + (b + 1) * dt - lo) / h)  # share of node s in bin b, the rest in b + 1
        H = np.zeros(nb + 2)
        bi = np.clip(b, -1, nb).astype(np.int64) + 1
        np.add.at(H, bi, f * frac)
        np.add.at(H, np.clip(b + 1, -1, nb).astype(np.int64) + 1, f * (1 - frac))
        out[5] = H[1:nb + 1]
    return out


def corner_quads(apex_z=1.0, width=0.3, height=0.3, gap=0.0, albedo_a=0.9, albedo_b=0.9, y0=0.0):
    """A concave 90-degree corner facing the wall: two panels in the planes z = apex_z + x (A, x < 0)
    and z = apex_z - x (B, x > 0), their front normals (1, 0, -1)/sqrt2 and (-1, 0, -1)/sqrt2 (toward
    the wall and each other), `width` along the slope, `height` along y centred at y0; each panel's
    inner edge is `gap` / 2 from the apex along x. Every wall point with x < apex_z sees each panel
    unoccluded by the other (the segment from the wall to one panel crosses the other's plane only
    beyond its end), and the panels see each other: visibility is 1 wherever both cosines are
    positive, as multibounce_quadrature assumes."""
    s = width / np.sqrt(2)
    g = gap / 2
    hy = height / 2
    # A: from its inner edge (x = -g) outward to x = -g - s, u along the slope; v along +y for A, -y for B,
    # so that u x v faces the wall and the other panel.
    oa = np.array([-g, y0 - hy, apex_z - g])
    ua = np.array([-s, 0, -s])
    va = np.array([0, height, 0])
    ob = np.array([g, y0 + hy, apex_z - g])
    ub = np.array([s, 0, -s])
    vb = np.array([0, -height, 0])
    return [(oa, ua, va, albedo_a), (ob, ub, vb, albedo_b)]


def quads_gltf(quads):
    """A glTF 2.0 document (bytes) of the quads (origin, u, v, albedo), one-sided, front = u x v."""
    import base64
    import json

    pos = []
    for o, u, v, _ in quads:
        o, u, v = (np.asarray(x, float) for x in (o, u, v))
        pos += [o, o + u, o + u + v, o + v]
    pos = np.asarray(pos, np.float32)
    idx = []
    for k in range(len(quads)):
        b = 4 * k
        idx += [b, b + 1, b + 2, b, b + 2, b + 3]  # (p1 - p0) x (p2 - p0) = u x (u + v) = u x v
    idx = np.asarray(idx, np.uint16)
    buf = pos.tobytes() + idx.tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "hidden", "mesh": 0}],
        "meshes": [{"primitives": []}],
        "materials": [],
        "buffers": [{"byteLength": len(buf),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": pos.nbytes},
                        {"buffer": 0, "byteOffset": pos.nbytes, "byteLength": idx.nbytes}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": pos.min(0).tolist(), "max": pos.max(0).tolist()}],
    }
    for k, (_, _, _, rho) in enumerate(quads):
        doc["accessors"].append({"bufferView": 1, "byteOffset": 12 * k, "componentType": 5123, "count": 6,
                                 "type": "SCALAR"})
        doc["materials"].append({"pbrMetallicRoughness": {"baseColorFactor": [rho, rho, rho, 1],
                                                          "metallicFactor": 0, "roughnessFactor": 1},
                                 "doubleSided": False})
        doc["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "indices": k + 1, "material": k})
    return json.dumps(doc).encode()

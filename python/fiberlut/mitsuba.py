"""A Mitsuba 3 BSDF plugin for fiberlut tables (docs/mitsuba.md).

    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")          # or scalar_rgb
    import fiberlut.mitsuba
    fiberlut.mitsuba.register()
    bsdf = mi.load_dict({"type": "fiberlut", "filename": "luts/default/blonde.flut",
                         "material": "blonde", "lobes": "r,tt,trt", "blur": 0.0})

Frame, h and sign conventions are those of Mitsuba's own ``hair`` BSDF: in the local
shading frame the fiber tangent is +y, longitudinal angles are θ = asin(w.y) and azimuths
φ = atan2(w.z, w.x), with Δφ = φo − φi. fiberlut's tangent ``u`` is −y of that frame (so
that Mitsuba's ``scale_tilt`` and fiberlut's ``alpha`` have the same sign and value; see
docs/mitsuba.md). The table is a far-field (h-averaged) function, so the offset
h = sin γi that Mitsuba's ``hair`` derives from ωi is not used.

``eval`` returns S (1/sr, no cosine factor, as Mitsuba's ``hair`` does), ``pdf`` the
sampler's density per steradian, and ``sample`` the weight S/pdf.

In the vectorized variants every method hands its whole wavefront to the native library in
one call (numpy in, numpy out, the GIL released, rayon inside); Mitsuba's symbolic loops
and calls cannot cross into it, so :func:`register` switches Dr.Jit to evaluated loops and
calls (``dr.JitFlag.SymbolicLoops`` / ``SymbolicCalls`` off) in those variants.
"""

from __future__ import annotations

import numpy as np

import fiberlut

#: fiberlut θ = THETA_SIGN · asin(w.y) in Mitsuba's local frame (see the module docstring).
THETA_SIGN = -1.0


def _mi():
    import mitsuba as mi

    return mi


def _flat(x):
    """A Mitsuba/Dr.Jit scalar or array as a flat float32 numpy array."""
    return np.asarray(x, dtype=np.float32).reshape(-1)


def _local_angles(x, y, z):
    """(θ, azimuth) of local directions in fiberlut's sign convention."""
    n = np.sqrt(x * x + y * y + z * z)
    n = np.where(n > 0, n, 1.0).astype(np.float32)
    s = np.clip(y / n, -1.0, 1.0)
    return (THETA_SIGN * np.arcsin(s)).astype(np.float32), np.arctan2(z, x).astype(np.float32)


class FiberlutBSDF:
    """Built by :func:`register` as a subclass of ``mitsuba.BSDF`` of the current variant."""


def _make_class():
    mi = _mi()
    import drjit as dr

    class FiberlutBSDF(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            if not "filename" in props:
                raise ValueError("fiberlut BSDF: the 'filename' property is required")
            self.filename = str(props["filename"])
            self.table = fiberlut.Table(self.filename)
            name = props["material"] if "material" in props else None
            self.material = self.table.material(None if name is None else str(name))
            keep = None
            if "lobes" in props:
                keep = tuple(s.strip() for s in str(props["lobes"]).split(",") if s.strip())
            blur = float(props["blur"]) if "blur" in props else 0.0
            self.lod = fiberlut.Lod(keep=keep, blur=blur)
            self.params = {}
            for axis in self.material.axes:
                if not axis in props:
                    raise ValueError(
                        f"material '{self.material.name}' has a parameter axis '{axis}': "
                        f"give the property '{axis}'"
                    )
                self.params[axis] = float(props[axis])
            flags = (
                mi.BSDFFlags.Glossy
                | mi.BSDFFlags.FrontSide
                | mi.BSDFFlags.BackSide
                | mi.BSDFFlags.Anisotropic
                | mi.BSDFFlags.NonSymmetric
            )
            self.m_components = [flags]
            self.m_flags = flags

        # -- conversions -----------------------------------------------------------------
        def _wi(self, si):
            return _flat(si.wi.x), _flat(si.wi.y), _flat(si.wi.z)

        def _angles(self, si, wo):
            ix, iy, iz = self._wi(si)
            ox, oy, oz = _flat(wo.x), _flat(wo.y), _flat(wo.z)
            ti, pi_ = _local_angles(ix, iy, iz)
            to, po = _local_angles(ox, oy, oz)
            return ti, to, (po - pi_).astype(np.float32)

        @staticmethod
        def _float(a):
            if dr.is_jit_v(mi.Float):
                return mi.Float(np.ascontiguousarray(a, dtype=np.float32))
            return float(a.reshape(-1)[0])

        def _color(self, rgb):
            if dr.is_jit_v(mi.Float):
                rgb = np.ascontiguousarray(rgb, dtype=np.float32)
                return mi.Color3f(mi.Float(rgb[:, 0].copy()), mi.Float(rgb[:, 1].copy()), mi.Float(rgb[:, 2].copy()))
            rgb = rgb.reshape(-1, 3)[0]
            return mi.Color3f(float(rgb[0]), float(rgb[1]), float(rgb[2]))

        def _enabled(self, ctx):
            return ctx.is_enabled(mi.BSDFFlags.Glossy, 0)

        # -- the BSDF interface ------------------------------------------------------------
        def eval(self, ctx, si, wo, active=True):
            if not self._enabled(ctx):
                return mi.Spectrum(0.0)
            ti, to, phi = self._angles(si, wo)
            e = self.material.eval(ti, to, phi, lobes=(), lod=self.lod, params=self.params)
            return dr.select(active, mi.Spectrum(self._color(e.total.reshape(-1, 3))), 0.0)

        def pdf(self, ctx, si, wo, active=True):
            if not self._enabled(ctx):
                return mi.Float(0.0)
            ti, to, phi = self._angles(si, wo)
            p = self.material.pdf(ti, to, phi, lod=self.lod, params=self.params)
            return dr.select(active, self._float(p.reshape(-1)), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def sample(self, ctx, si, sample1, sample2, active=True):
            n = max(dr.width(sample1), dr.width(sample2), dr.width(si.wi))
            bs = dr.zeros(mi.BSDFSample3f, n) if dr.is_jit_v(mi.Float) else mi.BSDFSample3f()
            if not self._enabled(ctx):
                return bs, mi.Spectrum(0.0)
            ix, iy, iz = self._wi(si)
            ti, phi_i = _local_angles(ix, iy, iz)
            u = np.stack(np.broadcast_arrays(_flat(sample1), _flat(sample2.x), _flat(sample2.y)), axis=-1)
            # Mitsuba's samplers draw from [0, 1); the table's sampler takes [0, 1].
            u = np.clip(u, 0.0, 1.0).astype(np.float32)
            s = self.material.sample(ti, u, lod=self.lod, params=self.params)
            phi_o = np.broadcast_to(phi_i, s.phi.shape) + s.phi
            t_loc = THETA_SIGN * s.theta_o
            ct = np.cos(t_loc)
            wo = np.stack([ct * np.cos(phi_o), np.sin(t_loc), ct * np.sin(phi_o)], axis=-1).astype(np.float32)
            ok = s.lobe != -2
            if dr.is_jit_v(mi.Float):
                bs.wo = mi.Vector3f(self._float(wo[:, 0]), self._float(wo[:, 1]), self._float(wo[:, 2]))
                bs.pdf = self._float(s.pdf)
                okm = mi.Bool(ok)
            else:
                bs.wo = mi.Vector3f(float(wo[0, 0]), float(wo[0, 1]), float(wo[0, 2]))
                bs.pdf = float(s.pdf[0])
                okm = bool(ok[0])
            bs.eta = 1.0
            bs.sampled_type = mi.UInt32(+mi.BSDFFlags.Glossy)
            bs.sampled_component = mi.UInt32(0)
            weight = mi.Spectrum(self._color(s.weight.reshape(-1, 3)))
            return bs, dr.select(active & okm, weight, 0.0)

        def traverse(self, callback):
            pass

        def parameters_changed(self, keys):
            pass

        def to_string(self):
            return f"FiberlutBSDF[filename={self.filename!r}, material={self.material.name!r}]"

    return FiberlutBSDF


def register(name: str = "fiberlut"):
    """Register the plugin as ``name`` in the current Mitsuba variant (call it again after
    switching variants). In JIT variants it also turns off Dr.Jit's symbolic loops and calls
    (see the module docstring)."""
    mi = _mi()
    import drjit as dr

    if mi.variant() is None:
        raise RuntimeError("set a Mitsuba variant first (mitsuba.set_variant)")
    cls = _make_class()
    if dr.is_jit_v(mi.Float):
        dr.set_flag(dr.JitFlag.SymbolicLoops, False)
        dr.set_flag(dr.JitFlag.SymbolicCalls, False)
    mi.register_bsdf(name, lambda props: cls(props))
    return cls

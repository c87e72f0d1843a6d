#!/usr/bin/python3
"""Writes a synthetic analysed run file (the layout `kdem analyze` writes) for developing and testing
scripts/hopper-report without a real simulation.

The fields follow the theory of docs hopper-study.md §7 (stresses, v_r = -A/r) on a folded
(r, theta_r) grid, with per-replica noise; means and standard errors are taken over the synthetic
replicas, derived fields (D, I, f, principal angles) are formed from each replica's noisy fields as
kdem does (hopper_fields.hpp), and the §6 fits are real least-squares fits of the synthetic means.
Mass-flow time series per replica are in CGS, with /summary_json holding the scales.

Usage: scripts/make-synthetic-analysis.py OUT.h5 [--replicas N] [--seed S] [--missing]
  --replicas N  number of synthetic replicas (default 3; 1 gives NaN standard errors)
  --missing     also knock out some data (a fit dataset, the static theory group, a mass-flow
                attribute, a whole field, random bins) to exercise the report's skipping logic
"""
import argparse
import json
import math

import h5py
import numpy as np

THETA_W = math.radians(15.0)
D_P_CM = 0.1
RHO_P = 2.5
G_CGS = 981.0
MU_W = 0.5
B_LAYER = 5.0  # layer thickness in d_p (CPU-sized scene)
FLOWING = dict(K=1.8, alpha=0.5, mu_e=0.30, a=30.0, F=0.4)
STATIC = dict(K=1.6, alpha=0.35, mu_e=0.22, a=0.0, F=0.0)


def kappa(tr, c):
    return c["K"] * (1.0 - c["alpha"] * tr**2)


def sigma_rr_theory(r, tr, c, R, phi):
    """§7 radial stress (dimensionless) at radius r, reduced angle tr, free surface R."""
    k = kappa(tr, c)
    p = k * (1.0 + c["mu_e"] / THETA_W) - 1.0
    A = c["a"] * (1.0 - c["F"] * tr**2)
    L = np.log(r / R)
    q1 = p - 1.0
    # [1 - (r/R)^q] / q -> -L as q -> 0
    grav = np.where(np.abs(q1) > 1e-9, -np.expm1(q1 * L) / np.where(q1 == 0, 1, q1), -L)
    inert = -np.expm1((p + 2.0) * L) / (p + 2.0)
    return phi * np.cos(tr * THETA_W) * r * grav - phi * A**2 / r**2 * inert


def internal_friction_theory(tr, c):
    k = kappa(tr, c)
    return np.sqrt((k - 1.0) ** 2 + 4.0 * (c["mu_e"] * tr * k) ** 2) / (k + 1.0)


def principal_angle(xy, xx, yy):
    return 0.5 * np.arctan2(2.0 * xy, xx - yy)


def strain_rates(v_r, v_t, r, tr):
    """kdem's finite differences (hopper_fields.cpp) on one replica's velocity grid."""
    dr = r[1] - r[0]
    dth = (tr[1] - tr[0]) * THETA_W
    R = r[:, None]
    dvr_dr = np.gradient(v_r, dr, axis=0)
    dvt_dr = np.gradient(v_t, dr, axis=0)
    dvr_dt = np.gradient(v_r, dth, axis=1)
    dvt_dt = np.gradient(v_t, dth, axis=1)
    D_rr = dvr_dr
    D_tt = dvt_dt / R + v_r / R
    D_rt = 0.5 * (dvt_dr - v_t / R + dvr_dt / R)
    return D_rr, D_tt, D_rt


def linfit(x, y):
    """y = c0 + c1 x by least squares; returns (c0, c1, se0, se1)."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    X = np.c_[np.ones_like(x), x]
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    res = y - X @ coef
    dof = max(len(y) - 2, 1)
    cov = np.linalg.inv(X.T @ X) * (res @ res) / dof
    return coef[0], coef[1], math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])


def make_bed(rng, nrep, r, tr, c, R, phi_bulk, flowing, r0):
    """Per-replica noisy fields -> dict of (mean, se) arrays."""
    Rg, Tg = np.meshgrid(r, tr, indexing="ij")
    inside = Rg < R
    fields = {k: [] for k in ("phi v_r v_theta sigma_rr sigma_tt sigma_rt D_rr D_tt D_rt inertial_number "
                              "internal_friction gamma gamma_D a_r").split()}
    phi0 = phi_bulk - (0.05 if flowing else 0.0) * np.exp(-(Rg - r0) / 3.0)
    s_rr0 = sigma_rr_theory(Rg, Tg, c, R, phi0)
    A = c["a"] * (1.0 - c["F"] * Tg**2)
    for _ in range(nrep):
        n = lambda scale: rng.normal(0.0, scale, Rg.shape)
        phi = phi0 + n(0.008)
        s_rr = s_rr0 * (1 + n(0.04)) + n(0.08)
        s_tt = kappa(Tg, c) * s_rr0 * (1 + n(0.04)) + n(0.08)
        s_rt = -c["mu_e"] * Tg * kappa(Tg, c) * s_rr0 * (1 + n(0.06)) + n(0.05)
        if flowing:
            v_r = -A / Rg * (1 + n(0.03))
            v_t = n(0.01)
            a_r = -(A**2) / Rg**3 + n(0.02)
        else:
            v_r, v_t, a_r = n(1e-3), n(1e-3), n(0.005)
        D_rr, D_tt, D_rt = strain_rates(v_r, v_t, r, tr)
        sig = 0.5 * (s_rr + s_tt)
        gdot = np.sqrt((D_rr - D_tt) ** 2 + 4 * D_rt**2)
        with np.errstate(invalid="ignore", divide="ignore"):
            I = np.where(sig > 0, gdot / np.sqrt(np.abs(sig)), np.nan)
            f = np.sqrt((s_tt - s_rr) ** 2 + 4 * s_rt**2) / 2 / sig
        vals = dict(phi=phi, v_r=v_r, v_theta=v_t, sigma_rr=s_rr, sigma_tt=s_tt, sigma_rt=s_rt, D_rr=D_rr,
                    D_tt=D_tt, D_rt=D_rt, inertial_number=I, internal_friction=f,
                    gamma=principal_angle(s_rt, s_rr, s_tt), gamma_D=principal_angle(D_rt, D_rr, D_tt), a_r=a_r)
        for k, v in vals.items():
            fields[k].append(np.where(inside, v, np.nan))
    out = {}
    for k, reps in fields.items():
        stack = np.array(reps)
        mean = stack.mean(axis=0)
        se = stack.std(axis=0, ddof=1) / math.sqrt(nrep) if nrep > 1 else np.full_like(mean, np.nan)
        out[k] = (mean, se)
    return out


def fit_bed(bed, r, tr, r0, lo, hi, flowing, excl):
    """The §6 fits on the synthetic means: stress ratios over the bulk, velocity per radius."""
    sel = (r - r0 >= lo) & (r - r0 <= hi)
    Tg = np.broadcast_to(tr, (len(r), len(tr)))[sel]
    s_rr, s_tt, s_rt = (bed[k][0][sel] for k in ("sigma_rr", "sigma_tt", "sigma_rt"))
    y = s_rt / s_tt
    ok = np.isfinite(y)
    mu_e = -np.sum(y[ok] * Tg[ok]) / np.sum(Tg[ok] ** 2)
    res = y[ok] + mu_e * Tg[ok]
    mu_e_se = math.sqrt(res @ res / max(ok.sum() - 1, 1) / np.sum(Tg[ok] ** 2))
    c0, c1, se0, se1 = linfit(Tg.ravel() ** 2, (s_tt / s_rr).ravel())
    K, alpha = c0, -c1 / c0
    alpha_se = abs(alpha) * math.hypot(se1 / c1, se0 / c0)
    fits = dict(mu_e=mu_e, mu_e_se=mu_e_se, K=K, K_se=se0, alpha=alpha, alpha_se=alpha_se)
    vfit = None
    if flowing:
        vr, v0, v0se, Fr, Frse = [], [], [], [], []
        for i, ri in enumerate(r):
            th_max = (THETA_W - math.asin(min(excl / ri, 1.0))) / THETA_W
            m = (tr <= th_max) & np.isfinite(bed["v_r"][0][i])
            if m.sum() < 3:
                continue
            a0, a1, s0, s1 = linfit(tr[m] ** 2, bed["v_r"][0][i, m])
            vr.append(ri), v0.append(-a0), v0se.append(s0), Fr.append(a1 / -a0)
            Frse.append(abs(a1 / a0) * math.hypot(s1 / a1, s0 / a0))
        vr, v0, v0se, Fr, Frse = map(np.array, (vr, v0, v0se, Fr, Frse))
        w = 1.0 / vr  # v_r0 = a / r: least squares through the origin in 1/r
        a = np.sum(v0 * w / v0se**2) / np.sum(w**2 / v0se**2)
        a_se = math.sqrt(1.0 / np.sum(w**2 / v0se**2))
        b = (vr - r0 >= lo) & (vr - r0 <= hi)
        F = np.mean(Fr[b])
        F_se = np.std(Fr[b], ddof=1) / math.sqrt(b.sum())
        fits.update(a=a, a_se=a_se, F=F, F_se=F_se)
        vfit = dict(vfit_r=vr, vfit_v_r0=v0, vfit_v_r0_se=v0se, vfit_F=Fr, vfit_F_se=Frse)
    return fits, vfit


def write_string(f, path, text):
    f.create_dataset(path, data=text, dtype=h5py.string_dtype("utf-8"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--replicas", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--missing", action="store_true")
    o = ap.parse_args()
    rng = np.random.default_rng(o.seed)
    nrep = max(o.replicas, 1)

    r0 = 8.0 / (2.0 * math.sin(THETA_W))  # D = 8
    r_d, r_s = 38.5, 42.0
    lo, hi, excl = 4.0, 18.0, 2.0
    r = r0 + 0.5 + np.arange(24.0)
    tr = (np.arange(15) + 0.5) / 15.0
    phi_s, phi_f = 0.60, 0.57

    static = make_bed(rng, nrep, r, tr, STATIC, r_s, phi_s, False, r0)
    flowing = make_bed(rng, nrep, r, tr, FLOWING, r_d, phi_f, True, r0)
    fits_s, _ = fit_bed(static, r, tr, r0, lo, hi, False, excl)
    fits_f, vfit = fit_bed(flowing, r, tr, r0, lo, hi, True, excl)

    mass_scale = RHO_P * math.sqrt(G_CGS) * D_P_CM**2.5  # g/s
    time_scale = math.sqrt(D_P_CM / G_CGS)  # s
    m_th = 2 * phi_f * fits_f["a"] * B_LAYER * THETA_W * (1 - fits_f["F"] / 3)
    m_true, tau_true = 0.95 * m_th, 1.9

    with h5py.File(o.out, "w") as f:
        f.attrs["git_hash"] = "synthetic0000"
        f.attrs["kdem_version"] = "0.0.0-synthetic"
        f.attrs["complete"] = 1
        write_string(f, "/config", "# synthetic run (scripts/make-synthetic-analysis.py)\n"
                     f"[particles]\ndiameter = {D_P_CM}\ndensity = {RHO_P}\n[walls]\nmu_w = {MU_W}\n")
        # Replicas: mass-flow time series in CGS.
        rates, fit_ms, fit_tau = [], [], []
        for k in range(nrep):
            t0 = np.arange(0.0, 0.14, 0.002)
            t1 = t0 + 0.002
            ms = m_true * (1 + rng.normal(0, 0.02))
            tau = tau_true * (1 + rng.normal(0, 0.08))
            tm = 0.5 * (t0 + t1) / time_scale
            rate = ms * (1 - np.exp(-tm / tau)) * (1 + rng.normal(0, 0.08, tm.shape))
            g = f.create_group(f"/replicas/replica_{k:03d}/mass_flow")
            g.create_dataset("bin_t0_s", data=t0)
            g.create_dataset("bin_t1_s", data=t1)
            g.create_dataset("bin_rate_gps", data=np.maximum(rate, 0) * mass_scale)
            g.attrs["fit_m_s_gps"] = ms * mass_scale
            g.attrs["fit_tau_s"] = tau * time_scale
            f[f"/replicas/replica_{k:03d}"].attrs["complete"] = 1
            rates.append(np.mean(rate[tm > 5 * tau_true])), fit_ms.append(ms), fit_tau.append(tau)
        se = (lambda v: np.std(v, ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan"))
        write_string(f, "/summary_json", json.dumps(
            {"replicas": nrep, "mass_flow_scale_gps": mass_scale, "time_scale_s": time_scale}, indent=2))

        an = f.create_group("/analysis")
        for k, v in dict(replicas_used=nrep, d_p_cm=D_P_CM, theta_w_rad=THETA_W, r0=r0, r_d=r_d, r_s=r_s,
                         bulk_lo=lo, bulk_hi=hi, phi_bulk_static=phi_s, phi_bulk_flowing=phi_f,
                         wall_exclusion=excl).items():
            an.attrs[k] = v
        an.create_dataset("r", data=r)
        an.create_dataset("theta_r", data=tr)
        for name, bed, fits, c, R in (("static", static, fits_s, STATIC, r_s),
                                      ("flowing", flowing, fits_f, FLOWING, r_d)):
            g = an.create_group(name)
            for k, (mean, sev) in bed.items():
                g.create_dataset(k, data=mean)
                g.create_dataset(k + "_se", data=sev)
            fg = g.create_group("fits")
            for k, v in fits.items():
                fg.attrs[k] = v
            fitted = dict(K=fits["K"], alpha=fits["alpha"], mu_e=fits["mu_e"], a=fits.get("a", 0.0),
                          F=fits.get("F", 0.0))
            tg = g.create_group("theory")
            rt = np.linspace(r0, R, 120)
            phi_b = phi_f if name == "flowing" else phi_s
            srr = sigma_rr_theory(rt, 0.0, fitted, R, phi_b)
            tg.create_dataset("r", data=rt)
            tg.create_dataset("sigma_rr", data=srr)
            tg.create_dataset("sigma_tt", data=fitted["K"] * srr)
            if name == "flowing":
                tg.create_dataset("v_r", data=-fitted["a"] / rt)
            tt = np.linspace(0.0, 1.0, 51)
            kap = kappa(tt, fitted)
            tg.create_dataset("theta_r", data=tt)
            tg.create_dataset("internal_friction", data=internal_friction_theory(tt, fitted))
            tg.create_dataset("rt_over_tt", data=-fitted["mu_e"] * tt)
            tg.create_dataset("tt_over_rr", data=kap)
            with np.errstate(divide="ignore", invalid="ignore"):
                tg.create_dataset("coaxiality_lhs", data=np.where(tt < 1, fitted["F"] / (THETA_W * (1 - tt**2)), np.nan))
                tg.create_dataset("coaxiality_rhs", data=np.where(kap > 1, fitted["mu_e"] * kap / (kap - 1), np.nan))
            K, mu = fitted["K"], fitted["mu_e"]
            B_a = 1 + MU_W / (0.6 if name == "flowing" else 0.9)
            tg.attrs["alpha_predicted"] = B_a * mu**2 * K * (K + 1) / (K - 1)
            tg.attrs["F_predicted"] = 2 * THETA_W * mu / ((1 - MU_W / 3) * (K - 1)) if name == "flowing" else np.nan
            tg.attrs["m_th"] = m_th if name == "flowing" else np.nan
        for k, v in vfit.items():
            an["flowing/fits"].create_dataset(k, data=v)
        mf = an.create_group("mass_flow")
        m_dot = float(np.mean(rates))
        for k, v in dict(m_dot=m_dot, m_dot_se=se(rates), m_th=m_th, C_m=m_dot / m_th, m_s_fit=np.mean(fit_ms),
                         m_s_fit_se=se(fit_ms), tau_fit=np.mean(fit_tau), tau_fit_se=se(fit_tau)).items():
            mf.attrs[k] = v

        if o.missing:
            del f["/analysis/flowing/fits/vfit_F"]
            del f["/analysis/static/theory"]
            del f["/analysis/flowing/gamma_D"]
            del f["/analysis/mass_flow"].attrs["tau_fit"]
            f["/analysis/static/sigma_rt"][...] = np.nan
            sr = f["/analysis/flowing/sigma_rr"]
            a = sr[...]
            a[rng.random(a.shape) < 0.15] = np.nan
            sr[...] = a
    print(f"wrote {o.out}: {nrep} replicas, flowing a={fits_f['a']:.3g} F={fits_f['F']:.3g} "
          f"mu_e={fits_f['mu_e']:.3g} K={fits_f['K']:.3g} alpha={fits_f['alpha']:.3g}, m_th={m_th:.4g}")


if __name__ == "__main__":
    main()

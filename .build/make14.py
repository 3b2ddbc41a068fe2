import nbformat as nbf

cells = []
def md(s, **meta):
    c = nbf.v4.new_markdown_cell(s.strip("\n")); c.metadata.update(meta); cells.append(c)
def code(s, tags=None, **meta):
    c = nbf.v4.new_code_cell(s.strip("\n"))
    if tags: c.metadata["tags"] = tags
    c.metadata.update(meta); cells.append(c)

md(r"""
# 14 · From SPH to star formation: self-gravity, the Jeans instability and gravitational collapse

*SPH in 1D, lesson 14 (beyond the exercise; the last lesson).* Previous: [13 · Your own SPH code](13_your_own_sph_code.ipynb).

Stars form where gas pulls itself together faster than its pressure pushes back. This lesson
adds gravity to the SPH gas of lessons 11 to 13 and measures SPH against the two exact results
of self-gravitating gas in 1D: the Jeans instability (small waves grow or oscillate) and the
cold collapse (Zel'dovich's solution, exact until the first shell crossing).

**What you will learn**

1. gravity in 1D: every particle is a sheet, its pull does not fall with distance, and in a
   periodic box the mean density must be taken out (the Jeans swindle);
2. the dispersion relation $\omega^2 = c_s^2k^2 - 4\pi G\rho_0$, the Jeans length and mass,
   and the growth time;
3. to measure SPH's growth rate and frequency against it, and SPH's error as an effective
   sound speed too high by a term in $(kh)^2$;
4. what artificial viscosity does to linear waves, and how many particles per Jeans length
   a collapse needs;
5. to write the sheet gravity, the growth-rate fit and a leapfrog step with gravity yourself.

Time: about 60 minutes of student work.
""")

md(r"""
## 1. Theory

### 1.1 Poisson's equation in 1D: a particle is a sheet

In 1D the potential obeys $\phi'' = 4\pi G\rho$. A point mass in 1D is an infinite plane
*sheet* of surface density $m$ in 3D. Its field is $g = -2\pi G m\,\mathrm{sign}(x - x_j)$: the
same strength at every distance. So the pull on particle $i$ depends only on how much mass lies
on each side:

$$ g_i = 2\pi G\,\big(M_{\rm right}(x_i) - M_{\rm left}(x_i)\big). \tag{1}$$

### 1.2 The periodic box and the Jeans swindle

A uniform gas in an infinite (or periodic) box has no consistent potential: $\phi'' = 4\pi G
\rho_0$ has no periodic solution. Jeans simply dropped the mean density and kept only the
perturbation. This "Jeans swindle" is justified in an expanding universe or in a box; it is
what every periodic gravity solver does:

$$ \phi'' = 4\pi G(\rho - \rho_0), \qquad \rho_0 = M/L. \tag{2}$$

The Green's function of one sheet in the box is then $2\pi G m(|d| - d^2/L)$ on the raw
separation $d \in (-L, L)$, and its gradient summed over all sheets gives

$$ g_i = -2\pi G\sum_j m_j\Big(\mathrm{sign}(x_i - x_j) - \frac{2(x_i - x_j)}{L}\Big) \tag{3}$$
$$ \phantom{g_i} = -4\pi G\Big[M(<x_i) - \rho_0\,(x_i - x_{\rm cm}) - \frac{M}{2}\Big], \tag{4}$$

with $M(<x_i)$ the mass left of $x_i$ *plus half of* $m_i$ (the sheet pulls itself neither way)
and $x_{\rm cm}$ the centre of mass. Equation (4) needs only a sort and a cumulative sum:
$O(N\log N)$, not the $O(N^2)$ of (3).

### 1.3 The dispersion relation

Linearise the isothermal equations, $\rho = \rho_0(1 + \delta)$, with (2):
$\ddot\delta = c_s^2\,\delta'' + 4\pi G\rho_0\,\delta$. A wave $\delta \propto e^{i(kx - \omega t)}$ obeys

$$ \omega^2 = c_s^2k^2 - 4\pi G\rho_0. \tag{5}$$

Waves shorter than the **Jeans length** oscillate (sound, slowed by gravity); longer ones grow
as $e^{\gamma t}$ with $\gamma = \sqrt{4\pi G\rho_0 - c_s^2k^2}$:

$$ k_J = \frac{\sqrt{4\pi G\rho_0}}{c_s}, \qquad \lambda_J = \frac{2\pi}{k_J} = c_s\sqrt{\frac{\pi}{G\rho_0}}, \qquad M_J = \rho_0\lambda_J \ \text{(per unit area)}. \tag{6}$$

The fastest growth, at $k \to 0$, has the **growth time** $t_g = 1/\sqrt{4\pi G\rho_0}$, the
free-fall time up to a factor of order one. Pressure cannot stop a region heavier than $M_J$.

### 1.4 Measuring it with particles

One wavelength fills the box $[0, 1)$, $k = 2\pi$; $c_s$ is set from $k/k_J$. The particles start
on a lattice displaced by $\psi(q) = -(A/k)\sin kq$, which makes $\delta = A\cos kq$. The mode's
amplitude is the Fourier amplitude of the particles,

$$ \delta_k(t) = \frac{2}{N}\sum_i \cos kx_i(t), \tag{7}$$

and the growth rate is the slope of $\ln|\delta_k|$ against $t$ over a window where the growing
mode dominates (from $1/\gamma$ on). SPH smooths over $h$; for a wave that acts like a slightly
higher sound speed, $c_{\rm eff} = c_s\,[1 + a(kh)^2]$, so SPH grows too slowly and oscillates
too fast. Step 3 measures $a$.

### 1.5 The cold collapse

With no pressure, before any two sheets cross, the mass left of a sheet never changes, so by
(4) every sheet feels $\ddot\psi = 4\pi G\rho_0\,\psi$: the **Zel'dovich solution**

$$ x(q, t) = q + \psi(q)\,e^{\sqrt{4\pi G\rho_0}\,t} \tag{8}$$

is exact in 1D far into the non-linear regime, until the first **shell crossing** at
$\partial x/\partial q = 0$: $A e^{\sqrt{4\pi G\rho_0}\,t_c} = 1$, $t_c = \ln(1/A)/\sqrt{4\pi G\rho_0}$.

### 1.6 The step with gravity

Gravity is one more acceleration; the leapfrog of lesson 12 stays **kick–drift–kick**:

$$ v^{1/2} = v + \tfrac{\Delta t}{2}\,g(x), \quad x' = x + \Delta t\,v^{1/2}\ (\mathrm{mod}\ L), \quad v' = v^{1/2} + \tfrac{\Delta t}{2}\,g(x'). \tag{9}$$
""")

code(r"""
import time

import matplotlib.pyplot as plt
import numpy as np
import ipywidgets

import sph_lib as sph
from sph_lib.course import checks, widgets
from sph_lib.hydro import fit_growth_rate, jeans_theory, run_cold_collapse, run_jeans
from sph_lib.plotting import LINE_STYLES, MARKERS

sph.use_course_style()
OMEGA0 = np.sqrt(4 * np.pi)  # sqrt(4 pi G rho0) with G = rho0 = 1: the growth rate at k -> 0
cpu_start = time.process_time()
""")

md(r"""
## 2. Practice

### Step 1: the pull of sheets, fast and exact

Equation (4) from the cumulative mass (`sph.self_gravity`) against the direct pair sum (3),
on 200 unequal sheets at random places in the box.
""")

code(r"""
rng = np.random.default_rng(1)
xs, ms = rng.random(200), rng.uniform(0.5, 1.5, 200) / 200
fast = sph.self_gravity(xs, m=ms, box=(0.0, 1.0))
direct = sph.gravity.direct_self_gravity(xs, m=ms, box=(0.0, 1.0))
isolated = sph.self_gravity(xs, m=ms)
print(f"largest |g|: {np.abs(fast).max():.4f}; cumulative mass against pair sum: "
      f"{np.abs(fast - direct).max():.1e}")
print(f"net force sum m g: box {np.dot(ms, fast):.1e}, isolated sheets {np.dot(ms, isolated):.1e}")
""")

md(r"""
The two forms of (3)–(4) agree to round-off, and the net force vanishes (printed): every pair's
two pulls cancel, as Newton's third law says.

### Step 2: one unstable mode

A mode at $k/k_J = 0.5$ with 64 particles per wavelength ($h$ = 1.2 spacings, M4, no
viscosity), started at $A = 10^{-4}$ on the growing mode.
""")

code(r"""
one = run_jeans(0.5, 64)
print(f"k/k_J = 0.5, 64 per wavelength: gamma measured {one.growth_rate:.5f}, theory "
      f"{one.theory:.5f}, error {100 * one.relative_error:+.2f} %, fit over t = "
      f"{one.fit_window[0]:.3f} to {one.fit_window[1]:.3f}")
print(f"momentum {one.momentum_error:.0e} of sum m|v|; energy {one.energy_error:.1e} of the peak "
      f"kinetic energy")
fig, ax = plt.subplots(figsize=(8, 4.5))
ax.semilogy(one.times, np.abs(one.mode_amplitude), color=sph.OKABE_ITO[1], marker=MARKERS[0],
            ms=3, ls="none", label=r"SPH, $|\delta_k|$ of (7)")
ax.semilogy(one.times, 1e-4 * np.exp(one.theory * one.times), color="k", lw=1,
            label=r"theory $A e^{\gamma t}$")
ax.axvspan(*one.fit_window, color=sph.OKABE_ITO[2], alpha=0.15, label="fit window")
ax.set(xlabel="time t", ylabel=r"mode amplitude $|\delta_k|$",
       title="Jeans mode at k/k_J = 0.5, 64 particles per wavelength: exponential growth")
ax.legend()
plt.show()
""", caption="Log-scale mode amplitude against time at k/k_J = 0.5, 64 particles per wavelength: the SPH points lie on the straight theory line A exp(gamma t); the shaded band is the fit window.")

md(r"""
*Figure: $|\delta_k|$ on a log scale against $t$, $k/k_J = 0.5$, 64 particles per wavelength: the
SPH points lie on the straight line of the theory; the shaded band is the fit window.*

The mode grows by $e^4$ and the fitted rate is 0.2 % below the theory (printed). Momentum is
conserved to round-off, energy to $9 \times 10^{-4}$ of the peak kinetic energy (printed).

### Step 3: growth and oscillation over $k/k_J$, and SPH's effective sound speed

The same run for unstable and stable modes at 64 particles per wavelength, and for
$k/k_J$ = 0.9 and 2 also at 32 and 128 ($h$ = 1.2 spacings; $kh = 2\pi \cdot 1.2/n$). For each, the sound speed that would give the
measured rate, $c_{\rm eff}$ from (5), and $a = (c_{\rm eff}/c_s - 1)/(kh)^2$.
""")

code(r"""
ratios = (0.3, 0.6, 0.9, 1.5, 2.0)
resolutions = (32, 64, 128)
runs = {}
for ratio in ratios:
    for n in resolutions:
        if n == 64 or ratio in (0.9, 2.0):
            runs[ratio, n, False] = one if (ratio, n) == (0.5, 64) else run_jeans(
                ratio, n, periods=1.25)


def effective_sound_speed(run):
    # the c_s that (5) needs for the measured rate: c^2 k^2 = 4 pi G rho0 -/+ measured^2
    sign = -1 if run.unstable else 1
    return np.sqrt(OMEGA0**2 + sign * run.measured**2) / (2 * np.pi) / run.sound_speed


print(f"{'k/k_J':>6} {'n/wavelength':>12} {'kh':>6} {'theory':>8} {'measured':>9} {'error':>8}"
      f" {'c_eff/c_s-1':>12} {'a':>6}")
for (ratio, n, _), run in sorted(runs.items()):
    kh = 2 * np.pi * 1.2 / n
    excess = effective_sound_speed(run) - 1
    print(f"{ratio:6.1f} {n:12d} {kh:6.3f} {run.theory:8.4f} {run.measured:9.4f} "
          f"{100 * run.relative_error:+7.2f}% {100 * excess:11.3f}% {excess / kh**2:6.3f}")
""")

code(r"""
fig, ax = plt.subplots(figsize=(8, 4.8))
grid = np.linspace(0.02, 3.2, 400)
theory_line = [jeans_theory(r) if abs(r - 1) > 1e-3 else 0.0 for r in grid]
ax.plot(grid[grid < 1], np.array(theory_line)[grid < 1], color="k", lw=1.2,
        label=r"theory: growth rate $\gamma$")
ax.plot(grid[grid > 1], np.array(theory_line)[grid > 1], color="k", lw=1.2, ls="--",
        label=r"theory: frequency $\omega$")
for k, n in enumerate(resolutions):
    points = sorted((r, run.measured) for (r, nn, _), run in runs.items() if nn == n)
    ax.plot(*zip(*points), ls="none", marker=MARKERS[k], color=sph.OKABE_ITO[k + 1],
            label=f"SPH, {n} per wavelength")
ax.axvline(1.0, color="0.6", lw=0.8)
ax.set(xlabel=r"$k / k_J$", ylabel=r"rate $\gamma$ or frequency $\omega$  [$\sqrt{4\pi G\rho_0}$ = 3.545]",
       title="The Jeans dispersion relation: SPH (h = 1.2 spacings) against theory")
ax.legend()
plt.show()
""", caption="Growth rate (left of k/k_J = 1) and frequency (right) against k/k_J: the theory curves and the SPH points at 32, 64 and 128 particles per wavelength, which lie on them.")

md(r"""
*Figure: the growth rate (left of $k/k_J = 1$) and the frequency (right) against $k/k_J$, theory
as lines, SPH at three resolutions as markers on them. The rate falls to zero at $k_J$.*

On the scale of the figure SPH follows the theory everywhere. The table shows the difference:
the error grows near $k_J$, where $\gamma$ is small and a small change of the sound speed
changes it much. Expressed as a sound speed the error is nearly the same for every $k/k_J$ and
falls as $(kh)^2$: the column $a$ is about 0.4 at every resolution (table). The exception is
$k/k_J = 0.3$, where $\gamma$ hardly depends on $c_s$, so turning its small error into a sound
speed magnifies the other errors (the fit's). SPH's wave is an
ordinary sound wave with a sound speed too high by about $0.4(kh)^2$: the kernel smooths the
pressure gradient, and the error is second order, as for the gradients of lesson 10.

### Step 4: what artificial viscosity does to a linear wave

The same modes with the shock viscosity of lesson 11 on ($\alpha = 1$, $\beta = 2$), 64 per
wavelength, against the runs without it (same $h$, same $N$). For a stable mode the damping
is the fall of the amplitude's peaks per period.
""")

code(r"""
def damping_per_period(run):
    # 1 - (|delta| at its second extremum) / A: the two extrema are one period apart
    a = run.mode_amplitude
    peaks = [i for i in range(1, a.size - 1) if abs(a[i]) >= abs(a[i - 1]) and abs(a[i]) >= abs(a[i + 1])]
    return 1 - abs(a[peaks[1]]) / abs(a[0]) if len(peaks) >= 2 else float("nan")


print(f"{'k/k_J':>6} {'n':>4} {'error, no viscosity':>20} {'with viscosity':>15} "
      f"{'damping/period off':>19} {'on':>7}")
for ratio in (0.9, 2.0):
    for n in (32, 64):
        off = runs[ratio, n, False]
        on = runs.setdefault((ratio, n, True), run_jeans(ratio, n, viscosity=True, periods=1.25))
        row = f"{ratio:6.1f} {n:4d} {100 * off.relative_error:+19.2f}% {100 * on.relative_error:+14.2f}%"
        if not off.unstable:
            row += f" {100 * damping_per_period(off):18.2f}% {100 * damping_per_period(on):6.2f}%"
        print(row)
""")

md(r"""
Viscosity slows the unstable mode further: at $k/k_J = 0.9$ the error roughly doubles (table).
It leaves the frequency of the stable mode as it was but damps it: 18 % of the amplitude per
period at 32 per wavelength, 10 % at 64, nothing without viscosity (table). The viscosity of lesson 11 acts wherever particles
approach, and in a wave half of them always do. It is meant for shocks. Codes therefore switch
it off where there is no shock: Morris & Monaghan (1997) let each particle's $\alpha$ decay
and rise only where $\nabla\cdot v < 0$; Cullen & Dehnen (2010) raise it only where the
compression is growing ($\frac{d}{dt}\nabla\cdot v < 0$), so that a wave is left alone. The rest
of this lesson runs without viscosity except where shocks form (Step 6).

### Step 5: the resolution criterion

A collapse in a code is only real if the code resolves the Jeans length: with too few
resolution elements per $\lambda_J$, the discrete noise itself can fragment (Truelove et al.
1997 ask for 4 cells per Jeans length on a grid; Bate & Burkert 1997 ask SPH to resolve the
Jeans mass with about twice the neighbour count). In 1D the analogue is the error against the
number of particles per Jeans length, $N_J = n\,\lambda_J/\lambda = n\,k/k_J$ (one wavelength in
the box), from the runs of Step 3 without viscosity.
""")

code(r"""
print(f"{'k/k_J':>6} {'n/wavelength':>12} {'N_J = n k/k_J':>14} {'lambda_J / h':>13} {'|error|':>9}")
table_nj = []
for (ratio, n, visc), run in sorted(runs.items()):
    if visc or ratio > 1:
        continue
    nj = n * ratio
    table_nj.append((nj, abs(run.relative_error), ratio))
    print(f"{ratio:6.1f} {n:12d} {nj:14.1f} {nj / 1.2:13.1f} {100 * abs(run.relative_error):8.3f}%")
""")

code(r"""
fig, ax = plt.subplots(figsize=(8, 4.5))
for k, ratio in enumerate(sorted({r for _, _, r in table_nj})):
    pts = sorted((nj, e) for nj, e, r in table_nj if r == ratio)
    ax.loglog(*zip(*pts), marker=MARKERS[k], color=sph.OKABE_ITO[k + 1],
              ls=LINE_STYLES[k % len(LINE_STYLES)], label=f"k/k_J = {ratio}")
ax.axhline(0.01, color="0.5", lw=0.8, ls=":", label="1 % error")
ax.set(xlabel=r"particles per Jeans length $N_J$ (h = 1.2 spacings)",
       ylabel="|growth-rate error|",
       title="Growth-rate error against the particles per Jeans length")
ax.legend()
plt.show()
""", caption="Log-log plot of the growth-rate error against the number of particles per Jeans length for three unstable k/k_J (0.3, 0.6, 0.9): the error falls with N_J; the mode near k_J (0.9) needs the most.")

md(r"""
*Figure: |growth-rate error| against particles per Jeans length, log-log, for the unstable modes;
the dotted line is 1 %.*

The error depends on $N_J$ and on how close the mode is to $k_J$ (table). Near $k_J$ the
growth is a small difference of two large terms, so the same sound-speed error costs more: at
$k/k_J = 0.9$, 29 particles per Jeans length leave a 10 % error and 115 are needed for 0.6 %
(table). A resolution criterion is therefore a bound on $N_J$ for the modes that matter; a real code must keep $N_J$ above such a bound *as the collapse proceeds*,
since $\lambda_J \propto \rho^{-1/2}$ shrinks as the gas gets denser.

### Step 6: the cold collapse, and pressure after shell crossing

No pressure, 256 particles, $A = 0.01$: SPH (gravity only, leapfrog with fixed
$\Delta t = 0.005/\sqrt{4\pi G\rho_0}$) against (8).
""")

code(r"""
cold = run_cold_collapse(256, 0.01)
print(f"shell crossing: measured t = {cold.crossing_time:.5f}, predicted ln(1/A)/sqrt(4 pi G rho0)"
      f" = {cold.crossing_time_theory:.5f}")
print(f"largest |x - x_Zel'dovich| up to 0.99 t_c: {cold.error_in_spacings():.1e} spacings")
warm = run_cold_collapse(64, 0.01, t_end=2.0, dt=0.02, sound_speed=0.2,
                         snapshots=(1.0, 1.3, 1.6, 2.0))
kj_warm = 0.2 * 2 * np.pi / OMEGA0
print(f"with pressure c_s = 0.2 (k/k_J = {kj_warm:.3f}), 64 particles: {warm.times.size - 1} steps")
print(f"{'t':>5} {'max rho':>8} {'particles with rho > 3':>23}")
for s in warm.evolution.snapshots:
    print(f"{s.t:5.2f} {s.rho.max():8.2f} {np.sum(s.rho > 3):23d}")
sheet = warm.evolution.snapshots[-1]
H = 0.2**2 / (np.pi * 1.0 * 1.0)  # isothermal sheet: scale height c_s^2 / (pi G Sigma)
print(f"isothermal sheet in equilibrium: scale height {H:.4f}, central density Sigma/(2H) = "
      f"{1 / (2 * H):.1f}")
""")

code(r"""
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6))
for k, frac in enumerate((0.0, 0.5, 0.8, 1.0)):
    i = int(np.argmin(np.abs(cold.times - frac * cold.crossing_time_theory)))
    shown = cold.times[i]
    ax1.plot(cold.q, cold.positions[i] - cold.q, ls="none", marker=MARKERS[k], ms=3,
             color=sph.OKABE_ITO[k + 1], label=f"SPH, t = {shown:.2f}")
    ax1.plot(cold.q, cold.zeldovich[i] - cold.q, color="k", lw=0.8)
ax1.plot([], [], color="k", lw=0.8, label="Zel'dovich (8)")
ax1.set(xlabel="Lagrangian position q", ylabel="displacement x - q",
        title="Cold collapse, 256 particles: SPH on Zel'dovich")
ax1.legend(fontsize=8)
for k, s in enumerate(warm.evolution.snapshots):
    x = np.mod(s.x + 0.5, 1.0) - 0.5  # the sheet forms at x = 0: centre it
    order = np.argsort(x)
    ax2.semilogy(x[order], s.rho[order], marker=MARKERS[k], ms=3, color=sph.OKABE_ITO[k + 1],
                 ls=LINE_STYLES[k % len(LINE_STYLES)], label=f"t = {s.t:.1f}")
ax2.set(xlabel="position x (centred on the sheet)", ylabel=r"SPH density $\rho$",
        title="With pressure c_s = 0.2, 64 particles: a dense sheet forms")
ax2.legend(fontsize=8)
plt.show()
""", caption="Left: displacement against Lagrangian position for the pressureless collapse at four times up to shell crossing, SPH markers on the Zel'dovich lines. Right: density against position with a little pressure at four times, log scale: a narrow dense sheet forms at x = 0.")

md(r"""
*Figure: left, the displacement $x - q$ of the pressureless collapse at four times up to shell
crossing, SPH markers on the Zel'dovich lines; right, with pressure ($c_s = 0.2$, 64 particles),
the density on a log scale at four times: the collapse stops in a narrow dense sheet.*

Without pressure, SPH follows (8) to a tiny fraction of a spacing and crosses at the predicted
time to five digits (printed): the gravity of sheets is exact, and only the leapfrog's
$\Delta t^2$ error is left. After the crossing there is nothing to stop the sheets: they pass
through each other and the 1D "dust" mixes in phase space.

With a little pressure the particles cannot pass. The infall is stopped in two shocks (this run
has viscosity on for them) and a dense sheet forms, tens of times denser than the mean (table).
Its density approaches the equilibrium of an isothermal self-gravitating sheet, whose central
density is printed. This is the 1D cartoon of star formation: a region bigger than the Jeans
length collapses until pressure, now at high density, supports it.

### Step 7: explore

Choose $k/k_J$ and the particles per wavelength: the measured mode against the theory, with
its error (the runs of Steps 3 and 4, made once). Below it, the collapse with pressure over time.
""")

code(r"""
from matplotlib.figure import Figure

choices = sorted({(r, n) for (r, n, v) in runs if not v})
ratio_slider = ipywidgets.SelectionSlider(options=sorted({r for r, _ in choices}), value=0.9,
                                          description="k/k_J", style={"description_width": "initial"})
n_slider = ipywidgets.SelectionSlider(options=list(resolutions), value=64,
                                      description="particles per wavelength",
                                      style={"description_width": "initial"})
mode_fig = Figure(figsize=(8, 4.2), layout="constrained")
mode_ax = mode_fig.subplots()
(sph_line,) = mode_ax.plot([], [], color=sph.OKABE_ITO[1], marker=".", ls="none", label="SPH")
(theory_curve,) = mode_ax.plot([], [], color="k", lw=1, label="theory")
mode_ax.set(xlabel="time t", ylabel=r"$\delta_k / A$", title="Jeans mode: SPH against theory")
mode_ax.legend(loc="upper left")


def show_mode(ratio, n):
    run = runs.get((ratio, n, False)) or runs[ratio, 64, False]
    n = run.settings["n_per_wavelength"]
    t = run.times
    exact = np.exp(run.theory * t) if run.unstable else np.cos(run.theory * t)
    sph_line.set_data(t, run.mode_amplitude / 1e-4)
    theory_curve.set_data(t, exact)
    mode_ax.set_xlim(0, t[-1])
    mode_ax.set_ylim(min(-1.1, 1.1 * exact.min()), 1.1 * max(exact.max(), 1))
    what = "growth rate" if run.unstable else "frequency"
    return (f"k/k_J = {ratio:g}, {n} per wavelength (h = 1.2 spacings): {what} {run.measured:.4f}, "
            f"theory {run.theory:.4f}, error {100 * run.relative_error:+.2f} %")


mode_explorer = widgets.Explorer("Jeans mode explorer", mode_fig,
                                 {"ratio": ratio_slider, "n": n_slider}, show_mode,
                                 [sph_line, theory_curve])
mode_explorer
""")

md(r"""
*Figure (explorer): the mode amplitude $\delta_k/A$ against time, SPH dots on the theory curve
($e^{\gamma t}$ or $\cos\omega t$) for the chosen $k/k_J$ and particles per wavelength. The
resolutions other than 64 were run only at $k/k_J$ = 0.9 and 2; elsewhere the explorer shows 64.*
""")

code(r"""
collapse_fig = Figure(figsize=(8, 4.2), layout="constrained")
cax = collapse_fig.subplots()
(collapse_points,) = cax.plot([], [], color=sph.OKABE_ITO[1], marker="o", ms=3, ls="none",
                              label="SPH particles, c_s = 0.2")
cax.set(xlim=(-0.5, 0.5), ylim=(0.05, 80), yscale="log", xlabel="position x (centred on the sheet)",
        ylabel=r"density $\rho$", title="Collapse with pressure: a dense sheet forms")
cax.legend(loc="upper right")
times_shown = [s.t for s in warm.evolution.snapshots]


def show_collapse(t):
    s = next(s for s in warm.evolution.snapshots if s.t == t)
    collapse_points.set_data(np.mod(s.x + 0.5, 1.0) - 0.5, s.rho)
    return f"t = {t:g} (shell crossing without pressure at {cold.crossing_time_theory:.3f}): max rho {s.rho.max():.1f}"


collapse_explorer = widgets.Explorer(
    "Collapse player", collapse_fig,
    {"t": ipywidgets.SelectionSlider(options=times_shown, value=times_shown[-1], description="t")},
    show_collapse, [collapse_points])
collapse_explorer
""")

md(r"""
*Figure (explorer): the density of the 64 particles with pressure against position at the
chosen time; the dense sheet forms at $x = 0$ after $t \approx 1.3$.*
""")

md(r"""**Without Python.** The collapse over time:""", tags=["report-only"], jupyter={"source_hidden": True})
code(r"""
# nbval-ignore-output (cell tag): the player's HTML gets a new random element id on every run
widgets.precomputed_sweep(collapse_explorer, "t", times_shown)
""", tags=["nbval-ignore-output", "report-only"],
     jupyter={"source_hidden": True, "outputs_hidden": True})
md(r"""
*Figure (player): the density with pressure at t = 1, 1.3, 1.6 and 2: a smooth wave, then the
collapse, then the dense sheet at x = 0.*
""")

md(r"""
## 3. Exercises

### Exercise 1: the sheet gravity from the cumulative mass

Write `my_sheet_gravity(x, m, G, L)`: positions `x` in $[0, L)$ in any order, masses `m` (an
array), return $g_i$ of (4) in the order of `x`. Sort (`np.argsort`), take the cumulative
mass (`np.cumsum`), and remember: half of $m_i$ belongs in $M(<x_i)$, the mean density is
subtracted through $\rho_0(x_i - x_{\rm cm})$, and the factor is $4\pi G$. The check compares
with the library on six sets of unequal sheets; `sph.self_gravity` is refused.
""")
code(r"""
def my_sheet_gravity(x, m, G, L):
    ### BEGIN SOLUTION
    order = np.argsort(x)
    left = np.empty_like(x)
    left[order] = np.cumsum(m[order]) - 0.5 * m[order]
    total = m.sum()
    centre = np.dot(m, x) / total
    return -4 * np.pi * G * (left - total / L * (x - centre) - total / 2)
    ### END SOLUTION
""")
code("checks.check_sheet_gravity(my_sheet_gravity)", tags=["check"])

md(r"""
### Exercise 2: the growth rate from a Fourier amplitude

Write `my_growth_rate(times, x, k, window)`: `x` has shape (times, N), one row of positions per
time. Compute $\delta_k$ of (7) at every time, then the least-squares slope of $\ln|\delta_k|$
against $t$ over the times with $t_0 \le t \le t_1$, `window = (t0, t1)` (`np.polyfit(t, y, 1)[0]`).
The check's runs hold a decaying mode too, so a fit over all times is off.
""")
code(r"""
def my_growth_rate(times, x, k, window):
    ### BEGIN SOLUTION
    delta = 2 / x.shape[1] * np.cos(k * x).sum(axis=1)
    inside = (times >= window[0]) & (times <= window[1])
    return np.polyfit(times[inside], np.log(np.abs(delta[inside])), 1)[0]
    ### END SOLUTION
""")
code("checks.check_growth_fit(my_growth_rate)", tags=["check"])

md(r"""
### Exercise 3: one leapfrog step with gravity

Write `my_step(x, v, m, G, L, dt)`: one kick–drift–kick step (9) of pressureless sheets in the
box $[0, L)$, with your `my_sheet_gravity` (or `sph.self_gravity`) for $g$. Wrap the positions
with `np.mod(x, L)` after the drift. Return `(x, v)`.
""")
code(r"""
def my_step(x, v, m, G, L, dt):
    ### BEGIN SOLUTION
    v_half = v + 0.5 * dt * my_sheet_gravity(x, m, G, L)
    x = np.mod(x + dt * v_half, L)
    return x, v_half + 0.5 * dt * my_sheet_gravity(x, m, G, L)
    ### END SOLUTION
""")
code("checks.check_gravity_step(my_step)", tags=["check"])

md(r"""
With your step, the cold collapse of Step 6 (64 particles, same $\Delta t$) against (8):
""")
code(r"""
q = (np.arange(64) + 0.5) / 64
psi = -(0.01 / (2 * np.pi)) * np.sin(2 * np.pi * q)
x_own, v_own = q + psi, OMEGA0 * psi
dt = 0.005 / OMEGA0
try:
    for _ in range(200):
        x_own, v_own = my_step(x_own, v_own, np.full(64, 1 / 64), 1.0, 1.0, dt)
except NotImplementedError:
    print("This step runs your my_step of Exercise 3: write it first, then run this cell again.")
else:
    exact_own = sph.zeldovich_positions(q, 200 * dt, 0.01)
    print(f"t = {200 * dt:.3f}: largest |x - x_Zel'dovich| = "
          f"{np.abs(x_own - exact_own).max() * 64:.1e} spacings")
""")

md(r"""
## 4. Questions, answered

1. *Why does a periodic box need the mean density subtracted, and what would $g$ of a uniform
   gas be without it?* A uniform gas has $\phi'' = 4\pi G\rho_0$, whose solution
   $\phi = 2\pi G\rho_0 x^2$ is not periodic: no periodic potential exists. With the isolated
   formula (1) a uniform lattice has $g$ growing linearly from the centre; the box form (4)
   gives zero on an even lattice, as symmetry demands.
2. *From the table of Step 3: at 32 particles per wavelength, which mode has the larger
   error, $k/k_J = 0.9$ or 2, and why, if the sound-speed error $a(kh)^2$ is the same?* The
   mode at 0.9: $\gamma^2 = \omega_0^2(1 - (k/k_J)^2)$ is a small difference near $k_J$, so a
   relative change $2a(kh)^2$ of $c_s^2k^2$ is multiplied by $(k/k_J)^2/(1 - (k/k_J)^2) \approx 4.3$
   in $\gamma^2$; at 2 the factor is $4/3$.
3. *A collapsing cloud gets denser. What happens to $\lambda_J$ and the $N_J$ of Step 5 for
   fixed particle masses?* $\lambda_J \propto \rho^{-1/2}$, while the spacing falls as
   $\rho^{-1}$ in 1D, so $N_J \propto \rho^{1/2}$ rises: in 1D a Lagrangian method resolves a
   collapse better as it proceeds. In 3D the spacing falls only as $\rho^{-1/3}$ and
   $N_J \propto \rho^{-1/6}$ falls: hence the Bate & Burkert criterion on the Jeans mass.
4. *Why does the pressureless run follow Zel'dovich so closely, but the run with pressure not?*
   Without pressure the SPH sums move nothing; only the exact sheet gravity and the leapfrog
   act. With pressure the solution is no longer (8): pressure slows the collapse before the
   crossing and stops it after.
""", tags=["answers"], student_source=r"""
## 4. Questions

Each needs a run of your own or a short argument.

1. *Why does a periodic box need the mean density subtracted, and what would $g$ of a uniform
   gas be without it?*
2. *From the table of Step 3: at 32 particles per wavelength, which mode has the larger
   error, $k/k_J = 0.9$ or 2, and why, if the sound-speed error $a(kh)^2$ is the same?*
3. *A collapsing cloud gets denser. What happens to $\lambda_J$ and the $N_J$ of Step 5 for
   fixed particle masses?*
4. *Why does the pressureless run follow Zel'dovich so closely, but the run with pressure not?*
""")

md(r"""
## 5. Summary

- In 1D a particle is a sheet; in a periodic box the mean density is subtracted (the Jeans
  swindle) and the pull follows from the cumulative mass, exactly, in $O(N\log N)$.
- SPH reproduces the Jeans dispersion relation; its error is an effective sound speed too high
  by about $0.4(kh)^2$, so it grows too slowly and oscillates too fast; the error is largest
  near $k_J$.
- Artificial viscosity damps linear waves and slows growth: codes switch it off away from
  shocks (Morris & Monaghan 1997, Cullen & Dehnen 2010).
- The error falls with the particles per Jeans length: resolve $\lambda_J$ (Truelove et al.
  1997, Bate & Burkert 1997).
- Without pressure SPH follows the Zel'dovich solution to shell crossing; with pressure the
  collapse ends in a dense sheet.

### What you can now do (lessons 01–14)

- place particles, choose $h$ and compute SPH densities, with their bias, noise and edge
  corrections (01–08);
- interpolate fields and gradients with SPH and measure their convergence (09–10);
- solve a Riemann problem exactly and run, measure and write an SPH gas-dynamics code
  (11–13);
- add self-gravity, test it against the Jeans instability and the cold collapse, and judge
  the resolution a collapse needs (14).
""")

nb = nbf.v4.new_notebook()
nb.cells = cells
nb.metadata["kernelspec"] = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
nb.metadata["summary"] = ("Self-gravity in 1D and the Jeans instability: sheet gravity in a periodic box, "
                          "SPH's growth rates against the dispersion relation, viscosity, the resolution "
                          "criterion, and the cold collapse against Zel'dovich.")
nbf.write(nb, "notebooks/14_self_gravity_and_the_jeans_instability.ipynb")

//! Dormand–Prince 8(5,3) explicit Runge–Kutta integrator with error control and a 7th-order
//! dense output (Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.5 and §II.6).
//!
//! Why this pair: the swing phase is smooth and non-stiff, so a high-order method takes few, long
//! steps at tight tolerance (here ~10⁻¹⁰), and its continuous extension lets the hybrid simulation
//! locate heel strikes and failures on the interpolant to round-off without extra steps. The dense
//! output costs three extra stages, so it is formed only for steps in which an event is bracketed.
//!
//! Only the first `error_components` of the state enter the error norm, so quadrature states
//! (hip work) ride along without constraining the step size.

/// A first-order autonomous system y' = f(y) of dimension `N`.
pub trait System<const N: usize> {
    /// Evaluates the right-hand side at `y` into `dy`.
    fn rhs(&self, y: &[f64; N], dy: &mut [f64; N]);
}

/// Tolerances and limits of the step-size controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step, in units of the independent variable (s).
    pub max_step: f64,
    /// How many leading state components enter the error norm.
    pub error_components: usize,
}

/// Outcome of one attempted step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The step met the tolerance; the stepper holds the new state.
    Accepted,
    /// The step was rejected; retry with the stepper's reduced proposal.
    Rejected,
}

/// The DOP853 stepper: stages of the last step and the controller's memory.
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    tol: Tolerances,
    /// Stages k1..k16 (index 0..15); k13 is f at the new point.
    k: [[f64; N]; 16],
    y_new: [f64; N],
    /// Proposed size of the next step, s.
    pub h_next: f64,
    fac_old: f64,
    last_rejected: bool,
    dense_ready: bool,
    /// f at the new point (k13) becomes k1 of the next attempt (FSAL); deferred so the dense
    /// output of the last step can still use its own k1.
    fsal_pending: bool,
    dense: [[f64; N]; 8],
    /// Start and size of the last accepted step.
    last_t: f64,
    last_h: f64,
    last_y: [f64; N],
    /// Number of right-hand-side evaluations so far.
    pub evaluations: u64,
}

// The published coefficients are kept digit for digit; the compiler rounds them.
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
mod tableau {
    /// Sparse rows of the Butcher matrix: (stage index, coefficient) pairs for stages 2..12
    /// and the three dense-output stages 14..16.
    pub const A2: [(usize, f64); 1] = [(0, 5.26001519587677318785587544488e-2)];
    pub const A3: [(usize, f64); 2] =
        [(0, 1.97250569845378994544595329183e-2), (1, 5.91751709536136983633785987549e-2)];
    pub const A4: [(usize, f64); 2] =
        [(0, 2.95875854768068491816892993775e-2), (2, 8.87627564304205475450678981324e-2)];
    pub const A5: [(usize, f64); 3] = [
        (0, 2.41365134159266685502369798665e-1),
        (2, -8.84549479328286085344864962717e-1),
        (3, 9.24834003261792003115737966543e-1),
    ];
    pub const A6: [(usize, f64); 3] = [
        (0, 3.7037037037037037037037037037e-2),
        (3, 1.70828608729473871279604482173e-1),
        (4, 1.25467687566822425016691814123e-1),
    ];
    pub const A7: [(usize, f64); 4] = [
        (0, 3.7109375e-2),
        (3, 1.70252211019544039314978060272e-1),
        (4, 6.02165389804559606850219397283e-2),
        (5, -1.7578125e-2),
    ];
    pub const A8: [(usize, f64); 5] = [
        (0, 3.70920001185047927108779319836e-2),
        (3, 1.70383925712239993810214054705e-1),
        (4, 1.07262030446373284651809199168e-1),
        (5, -1.53194377486244017527936158236e-2),
        (6, 8.27378916381402288758473766002e-3),
    ];
    pub const A9: [(usize, f64); 6] = [
        (0, 6.24110958716075717114429577812e-1),
        (3, -3.36089262944694129406857109825e0),
        (4, -8.68219346841726006818189891453e-1),
        (5, 2.75920996994467083049415600797e1),
        (6, 2.01540675504778934086186788979e1),
        (7, -4.34898841810699588477366255144e1),
    ];
    pub const A10: [(usize, f64); 7] = [
        (0, 4.77662536438264365890433908527e-1),
        (3, -2.48811461997166764192642586468e0),
        (4, -5.90290826836842996371446475743e-1),
        (5, 2.12300514481811942347288949897e1),
        (6, 1.52792336328824235832596922938e1),
        (7, -3.32882109689848629194453265587e1),
        (8, -2.03312017085086261358222928593e-2),
    ];
    pub const A11: [(usize, f64); 8] = [
        (0, -9.3714243008598732571704021658e-1),
        (3, 5.18637242884406370830023853209e0),
        (4, 1.09143734899672957818500254654e0),
        (5, -8.14978701074692612513997267357e0),
        (6, -1.85200656599969598641566180701e1),
        (7, 2.27394870993505042818970056734e1),
        (8, 2.49360555267965238987089396762e0),
        (9, -3.0467644718982195003823669022e0),
    ];
    pub const A12: [(usize, f64); 9] = [
        (0, 2.27331014751653820792359768449e0),
        (3, -1.05344954667372501984066689879e1),
        (4, -2.00087205822486249909675718444e0),
        (5, -1.79589318631187989172765950534e1),
        (6, 2.79488845294199600508499808837e1),
        (7, -2.85899827713502369474065508674e0),
        (8, -8.87285693353062954433549289258e0),
        (9, 1.23605671757943030647266201528e1),
        (10, 6.43392746015763530355970484046e-1),
    ];
    /// 8th-order weights (stages 1, 6..12).
    pub const B: [(usize, f64); 8] = [
        (0, 5.42937341165687622380535766363e-2),
        (5, 4.45031289275240888144113950566e0),
        (6, 1.89151789931450038304281599044e0),
        (7, -5.8012039600105847814672114227e0),
        (8, 3.1116436695781989440891606237e-1),
        (9, -1.52160949662516078556178806805e-1),
        (10, 2.01365400804030348374776537501e-1),
        (11, 4.47106157277725905176885569043e-2),
    ];
    /// 3rd-order embedded weights (subtracted from B for the secondary estimate).
    pub const BH: [(usize, f64); 3] = [
        (0, 0.244094488188976377952755905512e+00),
        (8, 0.733846688281611857341361741547e+00),
        (11, 0.220588235294117647058823529412e-01),
    ];
    /// 5th-order error estimate weights.
    pub const ER: [(usize, f64); 8] = [
        (0, 0.1312004499419488073250102996e-01),
        (5, -0.1225156446376204440720569753e+01),
        (6, -0.4957589496572501915214079952e+00),
        (7, 0.1664377182454986536961530415e+01),
        (8, -0.3503288487499736816886487290e+00),
        (9, 0.3341791187130174790297318841e+00),
        (10, 0.8192320648511571246570742613e-01),
        (11, -0.2235530786388629525884427845e-01),
    ];
    pub const A14: [(usize, f64); 8] = [
        (0, 5.61675022830479523392909219681e-2),
        (6, 2.53500210216624811088794765333e-1),
        (7, -2.46239037470802489917441475441e-1),
        (8, -1.24191423263816360469010140626e-1),
        (9, 1.5329179827876569731206322685e-1),
        (10, 8.20105229563468988491666602057e-3),
        (11, 7.56789766054569976138603589584e-3),
        (12, -8.298e-3),
    ];
    pub const A15: [(usize, f64); 8] = [
        (0, 3.18346481635021405060768473261e-2),
        (5, 2.83009096723667755288322961402e-2),
        (6, 5.35419883074385676223797384372e-2),
        (7, -5.49237485713909884646569340306e-2),
        (10, -1.08347328697249322858509316994e-4),
        (11, 3.82571090835658412954920192323e-4),
        (12, -3.40465008687404560802977114492e-4),
        (13, 1.41312443674632500278074618366e-1),
    ];
    pub const A16: [(usize, f64); 8] = [
        (0, -4.28896301583791923408573538692e-1),
        (5, -4.69762141536116384314449447206e0),
        (6, 7.68342119606259904184240953878e0),
        (7, 4.06898981839711007970213554331e0),
        (8, 3.56727187455281109270669543021e-1),
        (12, -1.39902416515901462129418009734e-3),
        (13, 2.9475147891527723389556272149e0),
        (14, -9.15095847217987001081870187138e0),
    ];
    /// Dense-output rows d4..d7 over stages 1, 6..16.
    pub const D: [[(usize, f64); 12]; 4] = [
        [
            (0, -0.84289382761090128651353491142e+01),
            (5, 0.56671495351937776962531783590e+00),
            (6, -0.30689499459498916912797304727e+01),
            (7, 0.23846676565120698287728149680e+01),
            (8, 0.21170345824450282767155149946e+01),
            (9, -0.87139158377797299206789907490e+00),
            (10, 0.22404374302607882758541771650e+01),
            (11, 0.63157877876946881815570249290e+00),
            (12, -0.88990336451333310820698117400e-01),
            (13, 0.18148505520854727256656404962e+02),
            (14, -0.91946323924783554000451984436e+01),
            (15, -0.44360363875948939664310572000e+01),
        ],
        [
            (0, 0.10427508642579134603413151009e+02),
            (5, 0.24228349177525818288430175319e+03),
            (6, 0.16520045171727028198505394887e+03),
            (7, -0.37454675472269020279518312152e+03),
            (8, -0.22113666853125306036270938578e+02),
            (9, 0.77334326684722638389603898808e+01),
            (10, -0.30674084731089398182061213626e+02),
            (11, -0.93321305264302278729567221706e+01),
            (12, 0.15697238121770843886131091075e+02),
            (13, -0.31139403219565177677282850411e+02),
            (14, -0.93529243588444783865713862664e+01),
            (15, 0.35816841486394083752465898540e+02),
        ],
        [
            (0, 0.19985053242002433820987653617e+02),
            (5, -0.38703730874935176555105901742e+03),
            (6, -0.18917813819516756882830838328e+03),
            (7, 0.52780815920542364900561016686e+03),
            (8, -0.11573902539959630126141871134e+02),
            (9, 0.68812326946963000169666922661e+01),
            (10, -0.10006050966910838403183860980e+01),
            (11, 0.77771377980534432092869265740e+00),
            (12, -0.27782057523535084065932004339e+01),
            (13, -0.60196695231264120758267380846e+02),
            (14, 0.84320405506677161018159903784e+02),
            (15, 0.11992291136182789328035130030e+02),
        ],
        [
            (0, -0.25693933462703749003312586129e+02),
            (5, -0.15418974869023643374053993627e+03),
            (6, -0.23152937917604549567536039109e+03),
            (7, 0.35763911791061412378285349910e+03),
            (8, 0.93405324183624310003907691704e+02),
            (9, -0.37458323136451633156875139351e+02),
            (10, 0.10409964950896230045147246184e+03),
            (11, 0.29840293426660503123344363579e+02),
            (12, -0.43533456590011143754432175058e+02),
            (13, 0.96324553959188282948394950600e+02),
            (14, -0.39177261675615439165231486172e+02),
            (15, -0.14972683625798562581422125276e+03),
        ],
    ];
}

/// y + h Σ a_j k_j over a sparse row. The row's length is a constant so that the sum unrolls
/// with its stage indices folded in (over a slice, LLVM keeps a loop for wasm32 that loads
/// every index and checks its bound).
#[inline(always)]
fn combine<const N: usize, const M: usize>(
    y: &[f64; N],
    h: f64,
    k: &[[f64; N]; 16],
    row: &[(usize, f64); M],
) -> [f64; N] {
    let mut out = *y;
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for &(j, a) in row {
            acc += a * k[j][i];
        }
        *o += h * acc;
    }
    out
}

/// Evaluates stage `idx`: k_idx = f(y + h Σ a_j k_j) over `row`.
#[inline(always)]
fn stage<S: System<N>, const N: usize, const M: usize>(
    sys: &S,
    y: &[f64; N],
    h: f64,
    k: &mut [[f64; N]; 16],
    idx: usize,
    row: &[(usize, f64); M],
) {
    let yi = combine(y, h, k, row);
    let mut out = [0.0; N];
    sys.rhs(&yi, &mut out);
    k[idx] = out;
}

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 1.0 / 3.0;
const FAC_MAX: f64 = 6.0;

impl<const N: usize> Dop853<N> {
    /// A stepper with the given tolerances and a first step proposal `h0` (s).
    pub fn new(tol: Tolerances, h0: f64) -> Self {
        Self {
            tol,
            k: [[0.0; N]; 16],
            y_new: [0.0; N],
            h_next: h0.min(tol.max_step),
            fac_old: 1e-4,
            last_rejected: false,
            dense_ready: false,
            fsal_pending: false,
            dense: [[0.0; N]; 8],
            last_t: 0.0,
            last_h: 0.0,
            last_y: [0.0; N],
            evaluations: 0,
        }
    }

    /// Restart at a new state (after an impact or a change of the right-hand side): recomputes
    /// f(y) and keeps the step-size proposal.
    pub fn reset<S: System<N>>(&mut self, sys: &S, y: &[f64; N]) {
        sys.rhs(y, &mut self.k[0]);
        self.evaluations += 1;
        self.dense_ready = false;
        self.fsal_pending = false;
        self.last_rejected = false;
    }

    /// Attempts one step of size `h` from (`t`, `y`); `reset` must have been called for `y`
    /// (the stepper keeps f(y) between accepted steps, FSAL). After a rejection,
    /// retry from the same `y`.
    pub fn attempt<S: System<N>>(&mut self, sys: &S, t: f64, y: &[f64; N], h: f64) -> StepOutcome {
        use tableau::*;
        if self.fsal_pending {
            self.k[0] = self.k[12];
            self.fsal_pending = false;
            self.dense_ready = false;
        }
        let k = &mut self.k;
        stage(sys, y, h, k, 1, &A2);
        stage(sys, y, h, k, 2, &A3);
        stage(sys, y, h, k, 3, &A4);
        stage(sys, y, h, k, 4, &A5);
        stage(sys, y, h, k, 5, &A6);
        stage(sys, y, h, k, 6, &A7);
        stage(sys, y, h, k, 7, &A8);
        stage(sys, y, h, k, 8, &A9);
        stage(sys, y, h, k, 9, &A10);
        stage(sys, y, h, k, 10, &A11);
        stage(sys, y, h, k, 11, &A12);
        self.evaluations += 11;
        let y_new = combine(y, h, k, &B);

        let (mut err, mut err2) = (0.0, 0.0);
        let n_err = self.tol.error_components.min(N);
        for i in 0..n_err {
            let sk = self.tol.atol + self.tol.rtol * y[i].abs().max(y_new[i].abs());
            let bsum = (y_new[i] - y[i]) / h;
            let mut e2 = bsum;
            for &(j, b) in &BH {
                e2 -= b * k[j][i];
            }
            let mut e = 0.0;
            for &(j, c) in &ER {
                e += c * k[j][i];
            }
            err2 += (e2 / sk) * (e2 / sk);
            err += (e / sk) * (e / sk);
        }
        let mut deno = err + 0.01 * err2;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err * (1.0 / (n_err as f64 * deno)).sqrt();

        // err^(1/8) by three square roots: exact per IEEE and far cheaper than pow. `f64::sqrt` is
        // the hardware instruction, correctly rounded on every target (so the same bits as
        // libm's), while libm's own is a software routine on wasm32.
        let fac11 = err.sqrt().sqrt().sqrt();
        if err <= 1.0 {
            let fac = (fac11 / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_new = (h / fac).min(self.tol.max_step);
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            self.fac_old = err.max(1e-4);
            let mut f_new = [0.0; N];
            sys.rhs(&y_new, &mut f_new);
            self.evaluations += 1;
            self.k[12] = f_new;
            self.last_t = t;
            self.last_h = h;
            self.last_y = *y;
            self.y_new = y_new;
            self.h_next = h_new;
            self.last_rejected = false;
            self.dense_ready = false;
            self.fsal_pending = true;
            StepOutcome::Accepted
        } else {
            self.h_next = h / (1.0 / FAC_MIN).min(fac11 / SAFETY);
            self.last_rejected = true;
            StepOutcome::Rejected
        }
    }

    /// State at the end of the last accepted step.
    pub fn y_new(&self) -> &[f64; N] {
        &self.y_new
    }

    /// f at the end of the last accepted step.
    pub fn f_new(&self) -> &[f64; N] {
        &self.k[12]
    }

    /// Prepares the dense output of the last accepted step (three extra stages, once per step).
    pub fn prepare_dense<S: System<N>>(&mut self, sys: &S) {
        use tableau::*;
        if self.dense_ready || !self.fsal_pending {
            return;
        }
        let (y, h) = (self.last_y, self.last_h);
        let k = &mut self.k;
        stage(sys, &y, h, k, 13, &A14);
        stage(sys, &y, h, k, 14, &A15);
        stage(sys, &y, h, k, 15, &A16);
        self.evaluations += 3;
        let y_new = self.y_new;
        for i in 0..N {
            let ydiff = y_new[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            self.dense[0][i] = y[i];
            self.dense[1][i] = ydiff;
            self.dense[2][i] = bspl;
            self.dense[3][i] = ydiff - h * k[12][i] - bspl;
            for (r, row) in D.iter().enumerate() {
                let mut acc = 0.0;
                for &(j, d) in row {
                    acc += d * k[j][i];
                }
                self.dense[4 + r][i] = h * acc;
            }
        }
        self.dense_ready = true;
    }

    /// Start time and size of the last accepted step, s.
    pub fn last_step(&self) -> (f64, f64) {
        (self.last_t, self.last_h)
    }

    /// Dense output at time `t` inside the last accepted step (`prepare_dense` first).
    #[inline]
    pub fn interpolate(&self, t: f64, out: &mut [f64; N]) {
        self.interpolate_leading(t, out);
    }

    /// Dense output of the leading `out.len()` components at `t` (`prepare_dense` first).
    #[inline]
    pub fn interpolate_leading(&self, t: f64, out: &mut [f64]) {
        debug_assert!(self.dense_ready && out.len() <= N);
        let s = (t - self.last_t) / self.last_h;
        let s1 = 1.0 - s;
        let c = &self.dense;
        for (i, o) in out.iter_mut().enumerate() {
            let conpar = c[4][i] + s * (c[5][i] + s1 * (c[6][i] + s * c[7][i]));
            *o = c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * conpar)));
        }
    }

    /// Interpolates only component `i` (cheap event functions).
    #[inline]
    pub fn interpolate_component(&self, t: f64, i: usize) -> f64 {
        let s = (t - self.last_t) / self.last_h;
        let s1 = 1.0 - s;
        let c = &self.dense;
        let conpar = c[4][i] + s * (c[5][i] + s1 * (c[6][i] + s * c[7][i]));
        c[0][i] + s * (c[1][i] + s1 * (c[2][i] + s * (c[3][i] + s1 * conpar)))
    }
}

/// Finds a sign change of `f` in [a, b] (f(a)·f(b) ≤ 0) to within `tol` by the Illinois variant
/// of regula falsi, which also copes with a jump (it then converges to the jump).
///
/// Stops early once a and b are adjacent doubles: `tol` can be finer than the spacing of the
/// doubles near a late time (1.1e-13 s beyond 512 s), and from there on no iteration could move
/// either end, so the result is the one the iteration limit would give, without its 200 calls.
pub fn find_root(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64, tol: f64) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut side = 0;
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let (lo, hi) = (a.min(b), a.max(b));
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > lo && c < hi) {
            c = 0.5 * (a + b);
            if !(c > lo && c < hi) {
                // No double lies between a and b.
                break;
            }
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    // Return the end on the "before" side of the sign change... the midpoint is within tol.
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Oscillator;
    impl System<2> for Oscillator {
        fn rhs(&self, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }

    fn integrate(rtol: f64, t_end: f64) -> ([f64; 2], Dop853<2>) {
        let tol = Tolerances { rtol, atol: rtol * 1e-2, max_step: 1.0, error_components: 2 };
        let mut st = Dop853::<2>::new(tol, 1e-3);
        let (mut t, mut y) = (0.0, [1.0, 0.0]);
        st.reset(&Oscillator, &y);
        while t < t_end {
            let h = st.h_next.min(t_end - t);
            if st.attempt(&Oscillator, t, &y, h) == StepOutcome::Accepted {
                t += h;
                y = *st.y_new();
            }
        }
        (y, st)
    }

    #[test]
    fn harmonic_oscillator_is_accurate_at_tight_tolerance() {
        let (y, _) = integrate(1e-12, 10.0);
        assert!((y[0] - libm::cos(10.0)).abs() < 1e-10, "{}", y[0] - libm::cos(10.0));
        assert!((y[1] + libm::sin(10.0)).abs() < 1e-10);
    }

    #[test]
    fn dense_output_matches_exact_solution_inside_steps() {
        let (_, mut st) = integrate(1e-11, 3.0);
        st.prepare_dense(&Oscillator);
        let (t0, h) = st.last_step();
        for j in 0..=10 {
            let t = t0 + h * j as f64 / 10.0;
            let mut y = [0.0; 2];
            st.interpolate(t, &mut y);
            assert!((y[0] - libm::cos(t)).abs() < 1e-9, "t={t}: {}", y[0] - libm::cos(t));
        }
    }

    #[test]
    fn root_finder_converges_on_smooth_and_jump_functions() {
        let r = find_root(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 1e-14);
        assert!((r - 2f64.sqrt()).abs() < 1e-13);
        let j = find_root(|x| if x < 0.3 { 1.0 } else { -1.0 }, 0.0, 1.0, 1.0, -1.0, 1e-12);
        assert!((j - 0.3).abs() < 1e-11);
    }

    /// Near t = 600 s adjacent doubles are 1.1e-13 apart, coarser than the event tolerance: the
    /// search ends at the two doubles around the root instead of spinning to the iteration limit.
    #[test]
    fn root_finder_stops_at_adjacent_doubles() {
        let jump: f64 = 600.123456789;
        let ulp = f64::from_bits(jump.to_bits() + 1) - jump;
        assert!(ulp > 1e-13);
        let mut calls = 0;
        let f = |x: f64| {
            calls += 1;
            if x < jump {
                1.0
            } else {
                -1.0
            }
        };
        let r = find_root(f, 600.0, 601.0, 1.0, -1.0, 1e-13);
        assert!((r - jump).abs() <= ulp, "{r} vs {jump}");
        // Bisection-like convergence needs about log2(1 s / ulp) = 43 halvings.
        assert!(calls < 100, "{calls} evaluations");
    }
}

//! Butcher tableaux of the embedded explicit Runge–Kutta pairs, as data.
//!
//! A tableau `(c, A, b)` advances `y' = f(t, y)` by
//!
//! ```text
//! k_i     = f(t0 + c_i h, y0 + h * sum_{j<i} a_ij k_j)
//! y1      = y0 + h * sum_i b_i k_i
//! err_e   = h * sum_i e_i k_i          (one vector per embedded estimator, e = b - b_hat)
//! ```
//!
//! Sources:
//! - DOPRI5: J. R. Dormand, P. J. Prince, "A family of embedded Runge–Kutta formulae",
//!   J. Comp. Appl. Math. 6 (1980) 19–26; dense output of L. F. Shampine, "Some practical
//!   Runge–Kutta formulas", Math. Comp. 46 (1986), as in E. Hairer's `dopri5.f`.
//! - DOP853: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*,
//!   2nd ed., Springer 1993, Sec. II.10, with the coefficients of Hairer's `dop853.f`
//!   (version of 2004): 12 stages of order 8, a 5th- and a 3rd-order error estimator, and
//!   three extra stages for the 7th-order dense output.
//!
//! `tests` below checks every order condition (all rooted trees up to the stated order).
//! The digits are those published; clippy's excessive-precision lint is silenced for them.
#![allow(clippy::excessive_precision)]

/// An explicit Runge–Kutta tableau with its embedded error estimators and dense output.
#[derive(Debug)]
pub struct Tableau {
    /// The pair's name (`dop853`, `dopri5`).
    pub name: &'static str,
    /// Order of the propagated solution `y1`.
    pub order: u32,
    /// Nodes `c_i`, one per stage (main stages first, then dense-output stages).
    pub c: &'static [f64],
    /// Row `i` holds `a_i0 .. a_i(i-1)`; row 0 is empty.
    pub a: &'static [&'static [f64]],
    /// Weights of the propagated solution, one per main stage.
    pub b: &'static [f64],
    /// Error estimators `(order of b_hat, e = b - b_hat)`.
    pub errors: &'static [(u32, &'static [f64])],
    /// Number of main stages (those that enter `y1`).
    pub stages: usize,
    /// Whether the last main stage is `f(t0 + h, y1)` (first-same-as-last).
    pub fsal_last_stage: bool,
    /// Dense output rows: coefficient vectors over all stages (see `Dense`).
    pub dense: &'static [&'static [f64]],
}

/// Dormand–Prince 5(4) with Shampine's 4th-order dense output. Stage 7 is FSAL.
pub static DOPRI5: Tableau = Tableau {
    name: "dopri5",
    order: 5,
    c: &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0],
        &[9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
        &[35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
    ],
    b: &[35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0],
    errors: &[(
        4,
        &[
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ],
    )],
    stages: 7,
    fsal_last_stage: true,
    dense: &[&[
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]],
};

/// Weights of DOP853's 8th-order solution.
const DOP853_B: [f64; 12] = [
    5.42937341165687622380535766363e-2,
    0.0,
    0.0,
    0.0,
    0.0,
    4.45031289275240888144113950566e0,
    1.89151789931450038304281599044e0,
    -5.8012039600105847814672114227e0,
    3.1116436695781989440891606237e-1,
    -1.52160949662516078556178806805e-1,
    2.01365400804030348374776537501e-1,
    4.47106157277725905176885569043e-2,
];

/// `b - b_hat3` of DOP853, where the 3rd-order `b_hat3` has weights `bhh1`, `bhh2`, `bhh3` at
/// stages 1, 9 and 12.
const DOP853_E3: [f64; 12] = {
    let mut e = DOP853_B;
    e[0] -= 0.244094488188976377952755905512e+00;
    e[8] -= 0.733846688281611857341361741547e+00;
    e[11] -= 0.220588235294117647058823529412e-01;
    e
};

/// Dormand–Prince 8(5,3) with 7th-order dense output (Hairer's DOP853).
///
/// Stages 1–12 are the method; stage 13 is `f(t0 + h, y1)` (FSAL); stages 14–16 exist
/// only for the dense output.
pub static DOP853: Tableau = Tableau {
    name: "dop853",
    order: 8,
    c: &[
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        0.333333333333333333333333333333e+00,
        0.25e+00,
        0.307692307692307692307692307692e+00,
        0.651282051282051282051282051282e+00,
        0.6e+00,
        0.857142857142857142857142857142e+00,
        1.0,
        1.0,
        0.1,
        0.2,
        0.777777777777777777777777777778e+00,
    ],
    a: &[
        &[],
        &[5.26001519587677318785587544488e-2],
        &[1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2],
        &[2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2],
        &[
            2.41365134159266685502369798665e-1,
            0.0,
            -8.84549479328286085344864962717e-1,
            9.24834003261792003115737966543e-1,
        ],
        &[
            3.7037037037037037037037037037e-2,
            0.0,
            0.0,
            1.70828608729473871279604482173e-1,
            1.25467687566822425016691814123e-1,
        ],
        &[
            3.7109375e-2,
            0.0,
            0.0,
            1.70252211019544039314978060272e-1,
            6.02165389804559606850219397283e-2,
            -1.7578125e-2,
        ],
        &[
            3.70920001185047927108779319836e-2,
            0.0,
            0.0,
            1.70383925712239993810214054705e-1,
            1.07262030446373284651809199168e-1,
            -1.53194377486244017527936158236e-2,
            8.27378916381402288758473766002e-3,
        ],
        &[
            6.24110958716075717114429577812e-1,
            0.0,
            0.0,
            -3.36089262944694129406857109825e0,
            -8.68219346841726006818189891453e-1,
            2.75920996994467083049415600797e1,
            2.01540675504778934086186788979e1,
            -4.34898841810699588477366255144e1,
        ],
        &[
            4.77662536438264365890433908527e-1,
            0.0,
            0.0,
            -2.48811461997166764192642586468e0,
            -5.90290826836842996371446475743e-1,
            2.12300514481811942347288949897e1,
            1.52792336328824235832596922938e1,
            -3.32882109689848629194453265587e1,
            -2.03312017085086261358222928593e-2,
        ],
        &[
            -9.3714243008598732571704021658e-1,
            0.0,
            0.0,
            5.18637242884406370830023853209e0,
            1.09143734899672957818500254654e0,
            -8.14978701074692612513997267357e0,
            -1.85200656599969598641566180701e1,
            2.27394870993505042818970056734e1,
            2.49360555267965238987089396762e0,
            -3.0467644718982195003823669022e0,
        ],
        &[
            2.27331014751653820792359768449e0,
            0.0,
            0.0,
            -1.05344954667372501984066689879e1,
            -2.00087205822486249909675718444e0,
            -1.79589318631187989172765950534e1,
            2.79488845294199600508499808837e1,
            -2.85899827713502369474065508674e0,
            -8.87285693353062954433549289258e0,
            1.23605671757943030647266201528e1,
            6.43392746015763530355970484046e-1,
        ],
        // Stage 13: f(t0 + h, y1), i.e. row = b.
        &DOP853_B,
        // Stages 14-16: dense output only.
        &[
            5.61675022830479523392909219681e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            2.53500210216624811088794765333e-1,
            -2.46239037470802489917441475441e-1,
            -1.24191423263816360469010140626e-1,
            1.5329179827876569731206322685e-1,
            8.20105229563468988491666602057e-3,
            7.56789766054569976138603589584e-3,
            -8.298e-3,
        ],
        &[
            3.18346481635021405060768473261e-2,
            0.0,
            0.0,
            0.0,
            0.0,
            2.83009096723667755288322961402e-2,
            5.35419883074385676223797384372e-2,
            -5.49237485713909884646569340306e-2,
            0.0,
            0.0,
            -1.08347328697249322858509316994e-4,
            3.82571090835658412954920192323e-4,
            -3.40465008687404560802977114492e-4,
            1.41312443674632500278074618366e-1,
        ],
        &[
            -4.28896301583791923408573538692e-1,
            0.0,
            0.0,
            0.0,
            0.0,
            -4.69762141536116384314449447206e0,
            7.68342119606259904184240953878e0,
            4.06898981839711007970213554331e0,
            3.56727187455281109270669543021e-1,
            0.0,
            0.0,
            0.0,
            -1.39902416515901462129418009734e-3,
            2.9475147891527723389556272149e0,
            -9.15095847217987001081870187138e0,
        ],
    ],
    b: &DOP853_B,
    errors: &[
        (
            5,
            &[
                0.1312004499419488073250102996e-01,
                0.0,
                0.0,
                0.0,
                0.0,
                -0.1225156446376204440720569753e+01,
                -0.4957589496572501915214079952e+00,
                0.1664377182454986536961530415e+01,
                -0.3503288487499736816886487290e+00,
                0.3341791187130174790297318841e+00,
                0.8192320648511571246570742613e-01,
                -0.2235530786388629525884427845e-01,
            ],
        ),
        (3, &DOP853_E3),
    ],
    stages: 12,
    fsal_last_stage: false,
    dense: &[
        &[
            -0.84289382761090128651353491142e+01,
            0.0,
            0.0,
            0.0,
            0.0,
            0.56671495351937776962531783590e+00,
            -0.30689499459498916912797304727e+01,
            0.23846676565120698287728149680e+01,
            0.21170345824450282767155149946e+01,
            -0.87139158377797299206789907490e+00,
            0.22404374302607882758541771650e+01,
            0.63157877876946881815570249290e+00,
            -0.88990336451333310820698117400e-01,
            0.18148505520854727256656404962e+02,
            -0.91946323924783554000451984436e+01,
            -0.44360363875948939664310572000e+01,
        ],
        &[
            0.10427508642579134603413151009e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            0.24228349177525818288430175319e+03,
            0.16520045171727028198505394887e+03,
            -0.37454675472269020279518312152e+03,
            -0.22113666853125306036270938578e+02,
            0.77334326684722638389603898808e+01,
            -0.30674084731089398182061213626e+02,
            -0.93321305264302278729567221706e+01,
            0.15697238121770843886131091075e+02,
            -0.31139403219565177677282850411e+02,
            -0.93529243588444783865713862664e+01,
            0.35816841486394083752465898540e+02,
        ],
        &[
            0.19985053242002433820987653617e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.38703730874935176555105901742e+03,
            -0.18917813819516756882830838328e+03,
            0.52780815920542364900561016686e+03,
            -0.11573902539959630126141871134e+02,
            0.68812326946963000169666922661e+01,
            -0.10006050966910838403183860980e+01,
            0.77771377980534432092869265740e+00,
            -0.27782057523535084065932004339e+01,
            -0.60196695231264120758267380846e+02,
            0.84320405506677161018159903784e+02,
            0.11992291136182789328035130030e+02,
        ],
        &[
            -0.25693933462703749003312586129e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.15418974869023643374053993627e+03,
            -0.23152937917604549567536039109e+03,
            0.35763911791061412378285349910e+03,
            0.93405324183624310003907691704e+02,
            -0.37458323136451633156875139351e+02,
            0.10409964950896230045147246184e+03,
            0.29840293426660503123344363579e+02,
            -0.43533456590011143754432175058e+02,
            0.96324553959188282948394950600e+02,
            -0.39177261675615439165231486172e+02,
            -0.14972683625798562581422125276e+03,
        ],
    ],
};

#[cfg(test)]
mod tests {
    //! Order conditions: for every rooted tree `t` with `|t| <= p`,
    //! `sum_i b_i Phi_i(t) = 1 / gamma(t)` (Hairer–Nørsett–Wanner I, Thm. II.2.13).
    use super::*;

    /// A rooted tree as the sorted list of its subtrees.
    #[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Debug)]
    struct Tree(Vec<Tree>);

    impl Tree {
        fn order(&self) -> usize {
            1 + self.0.iter().map(Tree::order).sum::<usize>()
        }
        fn gamma(&self) -> f64 {
            self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
        }
        /// `Phi_i(t) = prod_children (sum_j a_ij Phi_j(child))`, over the first `s` stages.
        fn phi(&self, a: &[&[f64]], s: usize) -> Vec<f64> {
            let mut out = vec![1.0; s];
            for child in &self.0 {
                let pc = child.phi(a, s);
                for (i, o) in out.iter_mut().enumerate() {
                    let row = a[i];
                    *o *= row.iter().zip(&pc).map(|(aij, p)| aij * p).sum::<f64>();
                }
            }
            out
        }
    }

    /// All rooted trees of exactly `n` vertices (as canonical, sorted child lists).
    fn trees(n: usize) -> Vec<Tree> {
        fn forests(n: usize, max: Option<&Tree>) -> Vec<Vec<Tree>> {
            // Multisets of trees with total order n, children in non-increasing order.
            if n == 0 {
                return vec![vec![]];
            }
            let mut out = Vec::new();
            for k in 1..=n {
                for t in trees(k) {
                    if max.is_some_and(|m| &t > m) {
                        continue;
                    }
                    for mut rest in forests(n - k, Some(&t)) {
                        rest.insert(0, t.clone());
                        out.push(rest);
                    }
                }
            }
            out
        }
        if n == 0 {
            return vec![];
        }
        let mut v: Vec<Tree> = forests(n - 1, None).into_iter().map(Tree).collect();
        for t in &mut v {
            t.0.sort_by(|a, b| b.cmp(a));
        }
        v.sort();
        v.dedup();
        v
    }

    /// Largest residual of the order conditions of order exactly `p` for weights `w`.
    fn residual(tab: &Tableau, w: &[f64], p: usize) -> f64 {
        trees(p)
            .iter()
            .map(|t| {
                let phi = t.phi(tab.a, w.len());
                let lhs: f64 = w.iter().zip(&phi).map(|(b, f)| b * f).sum();
                (lhs - 1.0 / t.gamma()).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn tree_counts_match_oeis_a000081() {
        let counts: Vec<usize> = (1..=8).map(|n| trees(n).len()).collect();
        assert_eq!(counts, vec![1, 1, 2, 4, 9, 20, 48, 115]);
    }

    fn check(tab: &Tableau) {
        for (i, row) in tab.a.iter().enumerate() {
            let s: f64 = row.iter().sum();
            assert!((s - tab.c[i]).abs() < 1e-14, "{}: row sum {i}", tab.name);
        }
        let p = tab.order as usize;
        for q in 1..=p {
            let r = residual(tab, tab.b, q);
            assert!(r < 1e-13, "{}: order condition {q} residual {r:e}", tab.name);
        }
        assert!(residual(tab, tab.b, p + 1) > 1e-6, "{} satisfies order {} too", tab.name, p + 1);
        for (order, e) in tab.errors {
            let bhat: Vec<f64> = tab.b.iter().zip(e.iter()).map(|(b, e)| b - e).collect();
            for q in 1..=*order as usize {
                let r = residual(tab, &bhat, q);
                assert!(r < 1e-13, "{}: embedded order {order} cond {q}: {r:e}", tab.name);
            }
        }
    }

    #[test]
    fn dopri5_order_conditions() {
        check(&DOPRI5);
    }

    #[test]
    fn dop853_order_conditions() {
        check(&DOP853);
    }
}

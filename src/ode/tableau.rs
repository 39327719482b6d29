//! The DOP853 coefficients of Hairer, Nørsett and Wanner (*Solving Ordinary Differential
//! Equations I*, 2nd ed., §II.10; the published `dop853.f` of 11/10/2008).
//!
//! Names follow `dop853.f` so every number can be checked against the published file:
//! `Ci` is the node of stage `i`, `Aij` the coupling of stage `i` to stage `j`, `Bi` the
//! 8th-order weights, `ERi` the 5th-order error combination, `BHHi` the 3rd-order
//! embedded weights and `Dij` the dense-output coefficients (rows 4–7 of the 7th-order
//! continuous extension). Stages are numbered 1–16 as in the paper: 1–12 advance the
//! solution, stage 13 is `F(t + h, y_new)` (first-same-as-last), 14–16 exist only for the
//! dense output. Nodes `C12 = C13 = 1` (the value `ode_solvers` 0.6.2 gets wrong).
//!
//! The literals keep every published digit (more than an f64 holds) so that they can be
//! compared with the source text character by character; the compiler rounds them
//! correctly.
#![allow(clippy::excessive_precision)]

// ---- Nodes ----------------------------------------------------------------------------
pub(crate) const C2: f64 = 0.526001519587677318785587544488e-01;
pub(crate) const C3: f64 = 0.789002279381515978178381316732e-01;
pub(crate) const C4: f64 = 0.118350341907227396726757197510e+00;
pub(crate) const C5: f64 = 0.281649658092772603273242802490e+00;
pub(crate) const C6: f64 = 0.333333333333333333333333333333e+00;
pub(crate) const C7: f64 = 0.25e+00;
pub(crate) const C8: f64 = 0.307692307692307692307692307692e+00;
pub(crate) const C9: f64 = 0.651282051282051282051282051282e+00;
pub(crate) const C10: f64 = 0.6e+00;
pub(crate) const C11: f64 = 0.857142857142857142857142857142e+00;
pub(crate) const C12: f64 = 1.0;
pub(crate) const C14: f64 = 0.1e+00;
pub(crate) const C15: f64 = 0.2e+00;
pub(crate) const C16: f64 = 0.777777777777777777777777777778e+00;

// ---- 8th-order weights (stages 2–5 have weight 0) --------------------------------------
pub(crate) const B1: f64 = 5.42937341165687622380535766363e-2;
pub(crate) const B6: f64 = 4.45031289275240888144113950566e0;
pub(crate) const B7: f64 = 1.89151789931450038304281599044e0;
pub(crate) const B8: f64 = -5.8012039600105847814672114227e0;
pub(crate) const B9: f64 = 3.1116436695781989440891606237e-1;
pub(crate) const B10: f64 = -1.52160949662516078556178806805e-1;
pub(crate) const B11: f64 = 2.01365400804030348374776537501e-1;
pub(crate) const B12: f64 = 4.47106157277725905176885569043e-2;

// ---- 3rd-order embedded weights (the `err2` estimator) ---------------------------------
pub(crate) const BHH1: f64 = 0.244094488188976377952755905512e+00;
pub(crate) const BHH2: f64 = 0.733846688281611857341361741547e+00;
pub(crate) const BHH3: f64 = 0.220588235294117647058823529412e-01;

// ---- 5th-order error combination (the `err` estimator) ---------------------------------
pub(crate) const ER1: f64 = 0.1312004499419488073250102996e-01;
pub(crate) const ER6: f64 = -0.1225156446376204440720569753e+01;
pub(crate) const ER7: f64 = -0.4957589496572501915214079952e+00;
pub(crate) const ER8: f64 = 0.1664377182454986536961530415e+01;
pub(crate) const ER9: f64 = -0.3503288487499736816886487290e+00;
pub(crate) const ER10: f64 = 0.3341791187130174790297318841e+00;
pub(crate) const ER11: f64 = 0.8192320648511571246570742613e-01;
pub(crate) const ER12: f64 = -0.2235530786388629525884427845e-01;

// ---- Couplings of stages 2–12 ----------------------------------------------------------
pub(crate) const A21: f64 = 5.26001519587677318785587544488e-2;

pub(crate) const A31: f64 = 1.97250569845378994544595329183e-2;
pub(crate) const A32: f64 = 5.91751709536136983633785987549e-2;

pub(crate) const A41: f64 = 2.95875854768068491816892993775e-2;
pub(crate) const A43: f64 = 8.87627564304205475450678981324e-2;

pub(crate) const A51: f64 = 2.41365134159266685502369798665e-1;
pub(crate) const A53: f64 = -8.84549479328286085344864962717e-1;
pub(crate) const A54: f64 = 9.24834003261792003115737966543e-1;

pub(crate) const A61: f64 = 3.7037037037037037037037037037e-2;
pub(crate) const A64: f64 = 1.70828608729473871279604482173e-1;
pub(crate) const A65: f64 = 1.25467687566822425016691814123e-1;

pub(crate) const A71: f64 = 3.7109375e-2;
pub(crate) const A74: f64 = 1.70252211019544039314978060272e-1;
pub(crate) const A75: f64 = 6.02165389804559606850219397283e-2;
pub(crate) const A76: f64 = -1.7578125e-2;

pub(crate) const A81: f64 = 3.70920001185047927108779319836e-2;
pub(crate) const A84: f64 = 1.70383925712239993810214054705e-1;
pub(crate) const A85: f64 = 1.07262030446373284651809199168e-1;
pub(crate) const A86: f64 = -1.53194377486244017527936158236e-2;
pub(crate) const A87: f64 = 8.27378916381402288758473766002e-3;

pub(crate) const A91: f64 = 6.24110958716075717114429577812e-1;
pub(crate) const A94: f64 = -3.36089262944694129406857109825e0;
pub(crate) const A95: f64 = -8.68219346841726006818189891453e-1;
pub(crate) const A96: f64 = 2.75920996994467083049415600797e1;
pub(crate) const A97: f64 = 2.01540675504778934086186788979e1;
pub(crate) const A98: f64 = -4.34898841810699588477366255144e1;

pub(crate) const A101: f64 = 4.77662536438264365890433908527e-1;
pub(crate) const A104: f64 = -2.48811461997166764192642586468e0;
pub(crate) const A105: f64 = -5.90290826836842996371446475743e-1;
pub(crate) const A106: f64 = 2.12300514481811942347288949897e1;
pub(crate) const A107: f64 = 1.52792336328824235832596922938e1;
pub(crate) const A108: f64 = -3.32882109689848629194453265587e1;
pub(crate) const A109: f64 = -2.03312017085086261358222928593e-2;

pub(crate) const A111: f64 = -9.3714243008598732571704021658e-1;
pub(crate) const A114: f64 = 5.18637242884406370830023853209e0;
pub(crate) const A115: f64 = 1.09143734899672957818500254654e0;
pub(crate) const A116: f64 = -8.14978701074692612513997267357e0;
pub(crate) const A117: f64 = -1.85200656599969598641566180701e1;
pub(crate) const A118: f64 = 2.27394870993505042818970056734e1;
pub(crate) const A119: f64 = 2.49360555267965238987089396762e0;
pub(crate) const A1110: f64 = -3.0467644718982195003823669022e0;

pub(crate) const A121: f64 = 2.27331014751653820792359768449e0;
pub(crate) const A124: f64 = -1.05344954667372501984066689879e1;
pub(crate) const A125: f64 = -2.00087205822486249909675718444e0;
pub(crate) const A126: f64 = -1.79589318631187989172765950534e1;
pub(crate) const A127: f64 = 2.79488845294199600508499808837e1;
pub(crate) const A128: f64 = -2.85899827713502369474065508674e0;
pub(crate) const A129: f64 = -8.87285693353062954433549289258e0;
pub(crate) const A1210: f64 = 1.23605671757943030647266201528e1;
pub(crate) const A1211: f64 = 6.43392746015763530355970484046e-1;

// ---- Couplings of the dense-output stages 14–16 ----------------------------------------
pub(crate) const A141: f64 = 5.61675022830479523392909219681e-2;
pub(crate) const A147: f64 = 2.53500210216624811088794765333e-1;
pub(crate) const A148: f64 = -2.46239037470802489917441475441e-1;
pub(crate) const A149: f64 = -1.24191423263816360469010140626e-1;
pub(crate) const A1410: f64 = 1.5329179827876569731206322685e-1;
pub(crate) const A1411: f64 = 8.20105229563468988491666602057e-3;
pub(crate) const A1412: f64 = 7.56789766054569976138603589584e-3;
pub(crate) const A1413: f64 = -8.298e-3;

pub(crate) const A151: f64 = 3.18346481635021405060768473261e-2;
pub(crate) const A156: f64 = 2.83009096723667755288322961402e-2;
pub(crate) const A157: f64 = 5.35419883074385676223797384372e-2;
pub(crate) const A158: f64 = -5.49237485713909884646569340306e-2;
pub(crate) const A1511: f64 = -1.08347328697249322858509316994e-4;
pub(crate) const A1512: f64 = 3.82571090835658412954920192323e-4;
pub(crate) const A1513: f64 = -3.40465008687404560802977114492e-4;
pub(crate) const A1514: f64 = 1.41312443674632500278074618366e-1;

pub(crate) const A161: f64 = -4.28896301583791923408573538692e-1;
pub(crate) const A166: f64 = -4.69762141536116384314449447206e0;
pub(crate) const A167: f64 = 7.68342119606259904184240953878e0;
pub(crate) const A168: f64 = 4.06898981839711007970213554331e0;
pub(crate) const A169: f64 = 3.56727187455281109270669543021e-1;
pub(crate) const A1613: f64 = -1.39902416515901462129418009734e-3;
pub(crate) const A1614: f64 = 2.9475147891527723389556272149e0;
pub(crate) const A1615: f64 = -9.15095847217987001081870187138e0;

// ---- Dense output, rows 4–7 (columns: stages 1, 6–16) ----------------------------------
pub(crate) const D41: f64 = -0.84289382761090128651353491142e+01;
pub(crate) const D46: f64 = 0.56671495351937776962531783590e+00;
pub(crate) const D47: f64 = -0.30689499459498916912797304727e+01;
pub(crate) const D48: f64 = 0.23846676565120698287728149680e+01;
pub(crate) const D49: f64 = 0.21170345824450282767155149946e+01;
pub(crate) const D410: f64 = -0.87139158377797299206789907490e+00;
pub(crate) const D411: f64 = 0.22404374302607882758541771650e+01;
pub(crate) const D412: f64 = 0.63157877876946881815570249290e+00;
pub(crate) const D413: f64 = -0.88990336451333310820698117400e-01;
pub(crate) const D414: f64 = 0.18148505520854727256656404962e+02;
pub(crate) const D415: f64 = -0.91946323924783554000451984436e+01;
pub(crate) const D416: f64 = -0.44360363875948939664310572000e+01;

pub(crate) const D51: f64 = 0.10427508642579134603413151009e+02;
pub(crate) const D56: f64 = 0.24228349177525818288430175319e+03;
pub(crate) const D57: f64 = 0.16520045171727028198505394887e+03;
pub(crate) const D58: f64 = -0.37454675472269020279518312152e+03;
pub(crate) const D59: f64 = -0.22113666853125306036270938578e+02;
pub(crate) const D510: f64 = 0.77334326684722638389603898808e+01;
pub(crate) const D511: f64 = -0.30674084731089398182061213626e+02;
pub(crate) const D512: f64 = -0.93321305264302278729567221706e+01;
pub(crate) const D513: f64 = 0.15697238121770843886131091075e+02;
pub(crate) const D514: f64 = -0.31139403219565177677282850411e+02;
pub(crate) const D515: f64 = -0.93529243588444783865713862664e+01;
pub(crate) const D516: f64 = 0.35816841486394083752465898540e+02;

pub(crate) const D61: f64 = 0.19985053242002433820987653617e+02;
pub(crate) const D66: f64 = -0.38703730874935176555105901742e+03;
pub(crate) const D67: f64 = -0.18917813819516756882830838328e+03;
pub(crate) const D68: f64 = 0.52780815920542364900561016686e+03;
pub(crate) const D69: f64 = -0.11573902539959630126141871134e+02;
pub(crate) const D610: f64 = 0.68812326946963000169666922661e+01;
pub(crate) const D611: f64 = -0.10006050966910838403183860980e+01;
pub(crate) const D612: f64 = 0.77771377980534432092869265740e+00;
pub(crate) const D613: f64 = -0.27782057523535084065932004339e+01;
pub(crate) const D614: f64 = -0.60196695231264120758267380846e+02;
pub(crate) const D615: f64 = 0.84320405506677161018159903784e+02;
pub(crate) const D616: f64 = 0.11992291136182789328035130030e+02;

pub(crate) const D71: f64 = -0.25693933462703749003312586129e+02;
pub(crate) const D76: f64 = -0.15418974869023643374053993627e+03;
pub(crate) const D77: f64 = -0.23152937917604549567536039109e+03;
pub(crate) const D78: f64 = 0.35763911791061412378285349910e+03;
pub(crate) const D79: f64 = 0.93405324183624310003907691704e+02;
pub(crate) const D710: f64 = -0.37458323136451633156875139351e+02;
pub(crate) const D711: f64 = 0.10409964950896230045147246184e+03;
pub(crate) const D712: f64 = 0.29840293426660503123344363579e+02;
pub(crate) const D713: f64 = -0.43533456590011143754432175058e+02;
pub(crate) const D714: f64 = 0.96324553959188282948394950600e+02;
pub(crate) const D715: f64 = -0.39177261675615439165231486172e+02;
pub(crate) const D716: f64 = -0.14972683625798562581422125276e+03;

// ---- The same numbers as sparse rows over 0-based stage indices -------------------------
//
// A row is a list of (stage index, coefficient); index `i` is stage `i + 1`. The
// integrator forms `Σ coefficient · k[index]` from these, so a zero coupling costs
// nothing and the rows read like the formulas in `dop853.f`.

/// One sparse linear combination of stage derivatives.
pub(crate) type Row<const M: usize> = [(usize, f64); M];

/// Nodes `c` of stages 1–16 (0-based), for the tests and the stage loop.
pub(crate) const C: [f64; 16] = [
    0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, C12, 1.0, C14, C15, C16,
];

pub(crate) const ROW2: Row<1> = [(0, A21)];
pub(crate) const ROW3: Row<2> = [(0, A31), (1, A32)];
pub(crate) const ROW4: Row<2> = [(0, A41), (2, A43)];
pub(crate) const ROW5: Row<3> = [(0, A51), (2, A53), (3, A54)];
pub(crate) const ROW6: Row<3> = [(0, A61), (3, A64), (4, A65)];
pub(crate) const ROW7: Row<4> = [(0, A71), (3, A74), (4, A75), (5, A76)];
pub(crate) const ROW8: Row<5> = [(0, A81), (3, A84), (4, A85), (5, A86), (6, A87)];
pub(crate) const ROW9: Row<6> = [(0, A91), (3, A94), (4, A95), (5, A96), (6, A97), (7, A98)];
pub(crate) const ROW10: Row<7> = [
    (0, A101),
    (3, A104),
    (4, A105),
    (5, A106),
    (6, A107),
    (7, A108),
    (8, A109),
];
pub(crate) const ROW11: Row<8> = [
    (0, A111),
    (3, A114),
    (4, A115),
    (5, A116),
    (6, A117),
    (7, A118),
    (8, A119),
    (9, A1110),
];
pub(crate) const ROW12: Row<9> = [
    (0, A121),
    (3, A124),
    (4, A125),
    (5, A126),
    (6, A127),
    (7, A128),
    (8, A129),
    (9, A1210),
    (10, A1211),
];
/// The 8th-order weights; also the couplings of stage 13 (evaluated at the new state).
pub(crate) const WEIGHTS: Row<8> = [
    (0, B1),
    (5, B6),
    (6, B7),
    (7, B8),
    (8, B9),
    (9, B10),
    (10, B11),
    (11, B12),
];
/// The 5th-order error combination.
pub(crate) const ERR5: Row<8> = [
    (0, ER1),
    (5, ER6),
    (6, ER7),
    (7, ER8),
    (8, ER9),
    (9, ER10),
    (10, ER11),
    (11, ER12),
];
/// The 3rd-order embedded weights.
pub(crate) const ERR3: Row<3> = [(0, BHH1), (8, BHH2), (11, BHH3)];

pub(crate) const ROW14: Row<8> = [
    (0, A141),
    (6, A147),
    (7, A148),
    (8, A149),
    (9, A1410),
    (10, A1411),
    (11, A1412),
    (12, A1413),
];
pub(crate) const ROW15: Row<8> = [
    (0, A151),
    (5, A156),
    (6, A157),
    (7, A158),
    (10, A1511),
    (11, A1512),
    (12, A1513),
    (13, A1514),
];
pub(crate) const ROW16: Row<8> = [
    (0, A161),
    (5, A166),
    (6, A167),
    (7, A168),
    (8, A169),
    (12, A1613),
    (13, A1614),
    (14, A1615),
];

/// Dense-output rows 4–7: coefficients of stages 1, 6–16 (0-based 0, 5–15).
pub(crate) const DENSE: [Row<12>; 4] = [
    [
        (0, D41),
        (5, D46),
        (6, D47),
        (7, D48),
        (8, D49),
        (9, D410),
        (10, D411),
        (11, D412),
        (12, D413),
        (13, D414),
        (14, D415),
        (15, D416),
    ],
    [
        (0, D51),
        (5, D56),
        (6, D57),
        (7, D58),
        (8, D59),
        (9, D510),
        (10, D511),
        (11, D512),
        (12, D513),
        (13, D514),
        (14, D515),
        (15, D516),
    ],
    [
        (0, D61),
        (5, D66),
        (6, D67),
        (7, D68),
        (8, D69),
        (9, D610),
        (10, D611),
        (11, D612),
        (12, D613),
        (13, D614),
        (14, D615),
        (15, D616),
    ],
    [
        (0, D71),
        (5, D76),
        (6, D77),
        (7, D78),
        (8, D79),
        (9, D710),
        (10, D711),
        (11, D712),
        (12, D713),
        (13, D714),
        (14, D715),
        (15, D716),
    ],
];

/// All couplings of stages 2–16 (0-based 1–15) as rows, for the tableau tests.
#[cfg(test)]
pub(crate) fn coupling_rows() -> [&'static [(usize, f64)]; 15] {
    [
        &ROW2, &ROW3, &ROW4, &ROW5, &ROW6, &ROW7, &ROW8, &ROW9, &ROW10, &ROW11, &ROW12, &WEIGHTS,
        &ROW14, &ROW15, &ROW16,
    ]
}

#[cfg(test)]
mod tests {
    //! Order conditions of the tableau, enumerated over all rooted trees (Butcher theory):
    //! a weight vector `w` integrates tree `τ` exactly when `Σ wᵢ Φᵢ(τ) = 1/γ(τ)`.
    #![allow(clippy::needless_range_loop)] // matrix-vector loops read like the sums

    use super::*;

    const S: usize = 16;

    /// The full 16×16 coupling matrix (stage 13 couples through the weights `b`).
    fn matrix() -> [[f64; S]; S] {
        let mut a = [[0.0; S]; S];
        for (i, row) in coupling_rows().iter().enumerate() {
            for &(j, v) in row.iter() {
                assert!(
                    j <= i,
                    "row of stage {} couples to later stage {}",
                    i + 2,
                    j + 1
                );
                a[i + 1][j] = v;
            }
        }
        a
    }

    fn dense_vector<const M: usize>(row: &Row<M>) -> [f64; S] {
        let mut v = [0.0; S];
        for &(j, x) in row {
            v[j] += x;
        }
        v
    }

    /// A rooted tree as the sorted indices of its children in the list `all_trees()`.
    struct Tree {
        order: usize,
        gamma: f64,
        /// `Φ(τ)` per stage for the 16-stage matrix.
        phi: [f64; S],
        /// Same with |a_ij|, to scale the tolerance by the size of the terms summed.
        phi_abs: [f64; S],
    }

    /// All rooted trees of order ≤ `max_order`, each exactly once.
    fn all_trees(max_order: usize) -> Vec<Tree> {
        let a = matrix();
        let mut trees: Vec<Tree> = vec![Tree {
            order: 1,
            gamma: 1.0,
            phi: [1.0; S],
            phi_abs: [1.0; S],
        }];
        for n in 2..=max_order {
            // Children: nondecreasing index sequences whose orders sum to n − 1.
            let mut found = Vec::new();
            let mut stack: Vec<(Vec<usize>, usize)> = vec![(Vec::new(), 0)];
            while let Some((children, sum)) = stack.pop() {
                if sum == n - 1 {
                    found.push(children);
                    continue;
                }
                let start = children.last().copied().unwrap_or(0);
                for (idx, t) in trees.iter().enumerate().skip(start) {
                    if sum + t.order < n {
                        let mut next = children.clone();
                        next.push(idx);
                        stack.push((next, sum + t.order));
                    }
                }
            }
            for children in found {
                let mut phi = [1.0; S];
                let mut phi_abs = [1.0; S];
                let mut gamma = n as f64;
                for &c in &children {
                    let child = &trees[c];
                    gamma *= child.gamma;
                    for i in 0..S {
                        let (mut v, mut va) = (0.0, 0.0);
                        for j in 0..S {
                            v += a[i][j] * child.phi[j];
                            va += a[i][j].abs() * child.phi_abs[j];
                        }
                        phi[i] *= v;
                        phi_abs[i] *= va;
                    }
                }
                trees.push(Tree {
                    order: n,
                    gamma,
                    phi,
                    phi_abs,
                });
            }
        }
        trees
    }

    /// Largest violation of `Σ wᵢ Φᵢ(τ) = target(τ)`, relative to `Σ |wᵢ| Φ|ᵢ(τ)| · ε`.
    fn worst(w: &[f64; S], trees: &[Tree], target: impl Fn(&Tree) -> f64) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for (idx, t) in trees.iter().enumerate() {
            let (mut v, mut scale) = (0.0, 0.0);
            for i in 0..S {
                v += w[i] * t.phi[i];
                scale += (w[i] * t.phi_abs[i]).abs();
            }
            let ratio = (v - target(t)).abs() / (scale * f64::EPSILON);
            if ratio > worst.0 {
                worst = (ratio, idx);
            }
        }
        worst
    }

    #[test]
    fn tree_enumeration_counts_are_the_known_ones() {
        let trees = all_trees(8);
        let mut count = [0usize; 9];
        for t in &trees {
            count[t.order] += 1;
        }
        // OEIS A000081.
        assert_eq!(count[1..], [1, 1, 2, 4, 9, 20, 48, 115]);
    }

    #[test]
    fn nodes_are_row_sums() {
        let a = matrix();
        for i in 1..S {
            let sum: f64 = a[i].iter().sum();
            let scale: f64 = a[i].iter().map(|x| x.abs()).sum();
            let tol = (4.0 * scale * f64::EPSILON).max(1e-15);
            assert!(
                (sum - C[i]).abs() <= tol,
                "stage {}: Σ a = {sum}, c = {}",
                i + 1,
                C[i]
            );
        }
        assert_eq!((C12, C[12]), (1.0, 1.0), "c12 = c13 = 1");
    }

    #[test]
    fn weights_satisfy_all_200_order_conditions_up_to_order_8() {
        let trees = all_trees(8);
        let b = dense_vector(&WEIGHTS);
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        for k in 1..=8 {
            let q: f64 = (0..S).map(|i| b[i] * C[i].powi(k - 1)).sum();
            assert!((q - 1.0 / k as f64).abs() < 1e-14, "Σ b c^{} = {q}", k - 1);
        }
        let (ratio, idx) = worst(&b, &trees, |t| 1.0 / t.gamma);
        assert!(ratio < 64.0, "tree {idx} violated by {ratio} ε-units");
        // The method is of order 8 exactly: some order-9 condition fails clearly.
        let nine = all_trees(9);
        let (ratio9, _) = worst(&b, &nine[200..], |t| 1.0 / t.gamma);
        assert!(ratio9 > 1e6, "order-9 conditions hold too ({ratio9})");
    }

    #[test]
    fn error_estimators_have_their_orders() {
        let trees = all_trees(6);
        // 5th-order estimator: b − b̂ with b̂ of order 5 annihilates trees of order ≤ 5.
        let er = dense_vector(&ERR5);
        let low: Vec<Tree> = all_trees(5);
        let (ratio, idx) = worst(&er, &low, |_| 0.0);
        assert!(ratio < 64.0, "ERR5 fails tree {idx} ({ratio} ε-units)");
        let (ratio6, _) = worst(&er, &trees[low.len()..], |_| 0.0);
        assert!(ratio6 > 1e6, "ERR5 annihilates order 6 too");
        // 3rd-order embedded weights.
        let bhh = dense_vector(&ERR3);
        let (ratio, idx) = worst(&bhh, &all_trees(3), |t| 1.0 / t.gamma);
        assert!(ratio < 64.0, "BHH fails tree {idx} ({ratio} ε-units)");
        assert!((bhh.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    /// Weights `b(s)` of the continuous extension at `θ = s`, as the integrator forms them.
    fn dense_weights(s: f64) -> [f64; S] {
        let b = dense_vector(&WEIGHTS);
        let mut e1 = [0.0; S];
        e1[0] = 1.0;
        let mut e13 = [0.0; S];
        e13[12] = 1.0;
        let w1 = b;
        let w2: [f64; S] = std::array::from_fn(|i| e1[i] - b[i]);
        let w3: [f64; S] = std::array::from_fn(|i| b[i] - e13[i] - w2[i]);
        let d: Vec<[f64; S]> = DENSE.iter().map(dense_vector).collect();
        let s1 = 1.0 - s;
        std::array::from_fn(|i| {
            let conv = d[0][i] + s * (d[1][i] + s1 * (d[2][i] + s * d[3][i]));
            s * (w1[i] + s1 * (w2[i] + s * (w3[i] + s1 * conv)))
        })
    }

    #[test]
    fn dense_output_satisfies_order_7_conditions_at_every_s() {
        let trees = all_trees(7);
        for s in [0.1, 0.25, 0.5, 0.77, 0.9, 1.0] {
            let w = dense_weights(s);
            let (ratio, idx) = worst(&w, &trees, |t| s.powi(t.order as i32) / t.gamma);
            assert!(ratio < 256.0, "s = {s}: tree {idx} off by {ratio} ε-units");
        }
        // Not order 8 in between (it is only at s = 1).
        let eight = all_trees(8);
        let (ratio, _) = worst(&dense_weights(0.5), &eight[85..], |t| {
            0.5f64.powi(t.order as i32) / t.gamma
        });
        assert!(ratio > 1e6);
    }
}

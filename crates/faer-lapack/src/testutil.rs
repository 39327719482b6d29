//! Test support: a seeded generator, column-major matrices with padding, naive
//! reference products and norms. Independent of the code under test (no faer).
#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas

/// xorshift64* generator: deterministic, seeded, good enough for test inputs.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [-1, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

pub const EPS: f64 = f64::EPSILON;

/// A column-major `rows × cols` matrix stored with leading dimension `ld ≥ rows`; the
/// padding rows hold a sentinel so tests can check they are neither read nor written.
#[derive(Clone, Debug)]
pub struct Cm {
    pub rows: usize,
    pub cols: usize,
    pub ld: usize,
    pub data: Vec<f64>,
}

impl Cm {
    pub fn new(rows: usize, cols: usize, ld: usize, fill: f64) -> Self {
        assert!(ld >= rows.max(1));
        Cm {
            rows,
            cols,
            ld,
            data: vec![fill; ld * cols.max(1)],
        }
    }

    pub fn random(rng: &mut Rng, rows: usize, cols: usize, pad: usize, pad_val: f64) -> Self {
        let mut m = Cm::new(rows, cols, rows.max(1) + pad, pad_val);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, rng.uniform());
            }
        }
        m
    }

    pub fn from_fn(rows: usize, cols: usize, pad: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut m = Cm::new(rows, cols, rows.max(1) + pad, f64::NAN);
        for j in 0..cols {
            for i in 0..rows {
                m.set(i, j, f(i, j));
            }
        }
        m
    }

    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i + j * self.ld]
    }

    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[i + j * self.ld] = v;
    }

    pub fn ld_i32(&self) -> i32 {
        self.ld as i32
    }

    pub fn ptr(&self) -> *const f64 {
        self.data.as_ptr()
    }

    pub fn ptr_mut(&mut self) -> *mut f64 {
        self.data.as_mut_ptr()
    }

    /// A compact copy of the logical part (padding dropped).
    pub fn dense(&self) -> Cm {
        Cm::from_fn(self.rows, self.cols, 0, |i, j| self.get(i, j))
    }

    pub fn transpose(&self) -> Cm {
        Cm::from_fn(self.cols, self.rows, 0, |i, j| self.get(j, i))
    }

    /// Max-abs entry.
    pub fn norm_max(&self) -> f64 {
        let mut m: f64 = 0.0;
        for j in 0..self.cols {
            for i in 0..self.rows {
                m = m.max(self.get(i, j).abs());
            }
        }
        m
    }

    /// Bitwise equality of the whole storage (logical part and padding).
    pub fn same_bits(&self, other: &Cm) -> bool {
        self.data.len() == other.data.len()
            && self
                .data
                .iter()
                .zip(&other.data)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// Naive triple-loop product `A·B`.
pub fn naive_mul(a: &Cm, b: &Cm) -> Cm {
    assert_eq!(a.cols, b.rows);
    Cm::from_fn(a.rows, b.cols, 0, |i, j| {
        (0..a.cols).map(|l| a.get(i, l) * b.get(l, j)).sum()
    })
}

/// `A − B` over the logical part.
pub fn sub(a: &Cm, b: &Cm) -> Cm {
    assert_eq!((a.rows, a.cols), (b.rows, b.cols));
    Cm::from_fn(a.rows, a.cols, 0, |i, j| a.get(i, j) - b.get(i, j))
}

pub fn identity(n: usize) -> Cm {
    Cm::from_fn(n, n, 0, |i, j| if i == j { 1.0 } else { 0.0 })
}

/// A random orthogonal `n × n` matrix: a product of `n` Householder reflectors.
pub fn random_orthogonal(rng: &mut Rng, n: usize) -> Cm {
    let mut q = identity(n);
    for _ in 0..n {
        let v: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        // q := q·(I − 2vvᵀ/vᵀv)
        for i in 0..n {
            let qv: f64 = (0..n).map(|l| q.get(i, l) * v[l]).sum();
            for j in 0..n {
                let val = q.get(i, j) - 2.0 * qv * v[j] / vv;
                q.set(i, j, val);
            }
        }
    }
    q
}

/// `Q·diag(d)·Qᵀ`, symmetrized exactly.
pub fn sym_from_spectrum(q: &Cm, d: &[f64]) -> Cm {
    let n = q.rows;
    let mut a = Cm::from_fn(n, n, 0, |i, j| {
        (0..n).map(|l| q.get(i, l) * d[l] * q.get(j, l)).sum()
    });
    for j in 0..n {
        for i in 0..j {
            let v = 0.5 * (a.get(i, j) + a.get(j, i));
            a.set(i, j, v);
            a.set(j, i, v);
        }
    }
    a
}

/// The `n × n` Hilbert matrix `1/(i + j + 1)`: SPD and badly conditioned.
pub fn hilbert(n: usize) -> Cm {
    Cm::from_fn(n, n, 0, |i, j| 1.0 / (i + j + 1) as f64)
}

/// Copies the logical part of `src` into a new matrix with `pad` padding rows filled
/// with `pad_val`.
pub fn padded(src: &Cm, pad: usize, pad_val: f64) -> Cm {
    let mut m = Cm::new(src.rows, src.cols, src.rows.max(1) + pad, pad_val);
    for j in 0..src.cols {
        for i in 0..src.rows {
            m.set(i, j, src.get(i, j));
        }
    }
    m
}

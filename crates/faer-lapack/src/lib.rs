//! Fortran-ABI BLAS/LAPACK symbols backed by faer. (Being written.)

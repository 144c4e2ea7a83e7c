//! Fixed-order products (platform-independent rounding) against nalgebra and by hand.
use nalgebra::{DMatrix, DVector};
use riskstl::system::{congruence, matmul, matvec, SystemError};

#[test]
fn matmul_by_hand_and_against_nalgebra() {
    let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let b = DMatrix::from_row_slice(3, 2, &[7.0, 8.0, 9.0, 10.0, 11.0, 12.0]);
    // [[1*7+2*9+3*11, 1*8+2*10+3*12], [4*7+5*9+6*11, 4*8+5*10+6*12]]
    assert_eq!(
        matmul(&a, &b).unwrap(),
        DMatrix::from_row_slice(2, 2, &[58.0, 64.0, 139.0, 154.0])
    );
    let x = DVector::from_vec(vec![1.0, -1.0, 2.0]);
    assert_eq!(matvec(&a, &x).unwrap(), DVector::from_vec(vec![5.0, 11.0]));
    // 9x9 (nalgebra's matrixmultiply path): same up to rounding.
    let m = DMatrix::from_fn(9, 9, |i, j| ((i * 7 + j * 3) % 11) as f64 / 7.0 - 0.6);
    let n = DMatrix::from_fn(9, 9, |i, j| ((i * 5 + j * 2) % 13) as f64 / 3.0 - 1.9);
    assert!((matmul(&m, &n).unwrap() - &m * &n).abs().max() < 1e-12);
    let s = &n * n.transpose();
    assert!(
        (congruence(&m, &s).unwrap() - &m * &s * m.transpose())
            .abs()
            .max()
            < 1e-11
    );
}

#[test]
fn matmul_sums_in_ascending_order() {
    // (1e16 + 1) - 1e16 = 0 in ascending order (1 is absorbed), but 1 in another order.
    let a = DMatrix::from_row_slice(1, 3, &[1e16, 1.0, -1e16]);
    let b = DMatrix::from_element(3, 1, 1.0);
    assert_eq!(matmul(&a, &b).unwrap()[(0, 0)], 0.0);
    let x = DVector::from_element(3, 1.0);
    assert_eq!(matvec(&a, &x).unwrap()[0], 0.0);
}

#[test]
fn mismatched_shapes_are_errors_not_prefix_products() {
    // issue 14: a 2x3 times a 2x2 used to multiply over the common prefix (k < 2)
    let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    let b = DMatrix::identity(2, 2);
    assert_eq!(
        matmul(&a, &b),
        Err(SystemError::Dimension(
            "matmul: 2x3 times 2x2 (inner dimensions 3 and 2 differ)".into()
        ))
    );
    assert_eq!(
        matvec(&a, &DVector::from_vec(vec![1.0, 1.0])),
        Err(SystemError::Dimension(
            "matvec: 2x3 times a vector of 2 entries".into()
        ))
    );
    // a non-square middle factor, and an a whose columns do not match a square s
    assert!(matches!(
        congruence(&b, &a),
        Err(SystemError::Dimension(m)) if m.contains("not square")
    ));
    assert!(matches!(
        congruence(&a, &b),
        Err(SystemError::Dimension(m)) if m.contains("inner dimensions 3 and 2")
    ));
    // the empty product: 2x0 times 0x3 is the 2x3 zero matrix
    let z = matmul(&DMatrix::zeros(2, 0), &DMatrix::zeros(0, 3)).unwrap();
    assert_eq!(z, DMatrix::zeros(2, 3));
}

use flapopt::physics::model::Model;
use flapopt::physics::{DofMat, DofVec};
fn main() {
    let p = flapopt::test_models::hawkmoth();
    let m = Model::new(&p).unwrap();
    let w = DofVec::from_column_slice(&[0.5, -0.3, 0.05, 0.1, -1e-6, 0.01, 0.02]);
    let wd = DofVec::from_column_slice(&[100.0, -150.0, 10.0, 20.0, 0.0001, 3.0, 5.0]);
    let wdd = DofVec::from_column_slice(&[-9e3, 4e3, 2e3, -6e3, 0.01, 800.0, -1e3]);
    let dt = 1.0 / 25.0 / 400.0;
    let cq = 0.25 * dt * dt;
    let cv = 0.5 * dt;
    let d = m.driver(0.003);
    let s = m.iteration_matrix(&w, &wd, cq);
    let f0 = m.forces(&d, &w, &wd, &wdd).residual;
    let mut j = DofMat::zeros();
    for i in 0..7 {
        let h = 1e-3 * (1.0 + wdd[i].abs()) * if i == 4 { 1e-4 } else { 1.0 };
        let mut a = wdd;
        a[i] += h;
        let mut ww = w;
        ww[i] += cq * h;
        let mut vv = wd;
        vv[i] += cv * h;
        let f1 = m.forces(&d, &ww, &vv, &a).residual;
        j.set_column(i, &((f1 - f0) / h));
    }
    println!("S = {:.3e}", s);
    println!("J = {:.3e}", j);
    let e = s.lu().solve(&(j - s)).unwrap();
    println!("S^-1 (J-S) = {:.3e}", e);
    println!("eig {:?}", e.complex_eigenvalues().map(|c| c.norm()));
}

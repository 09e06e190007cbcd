use flapopt::physics::{model::Model, DofVec};
use std::time::Instant;
fn main() {
    let p = flapopt::test_models::hawkmoth();
    let m = Model::new(&p).unwrap();
    let mut pv = p.clone();
    pv.air.density_kg_m3 = 0.0;
    let mv = Model::new(&pv).unwrap();
    let w = DofVec::from_column_slice(&[0.5, -0.3, 0.05, 0.1, -1e-6, 0.01, 0.02]);
    let wd = DofVec::from_column_slice(&[100.0, -150.0, 10.0, 20.0, 0.0001, 3.0, 5.0]);
    let wdd = DofVec::from_column_slice(&[-9e3, 4e3, 2e3, -6e3, 0.01, 800.0, -1e3]);
    let d = m.driver(0.003);
    let n = 100000;
    let t = Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += m.forces(&d, &w, &wd, &wdd).residual[0];
    }
    println!("full forces {:?}/eval", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        acc += mv.forces(&d, &w, &wd, &wdd).residual[0];
    }
    println!("vacuum forces {:?}/eval", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        acc += m.plate.gradient(&m.gauss, &w)[3];
    }
    println!("strain gradient {:?}/eval {acc}", t.elapsed() / n);
}

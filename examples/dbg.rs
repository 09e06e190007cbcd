use flapopt::integrate::newmark::Newmark;
use flapopt::physics::model::Model;
use flapopt::physics::DofVec;
use flapopt::simulate::Stats;
fn main() {
    let mut p = flapopt::test_models::hawkmoth();
    let args: Vec<String> = std::env::args().collect();
    if args.len() > 1 && args[1] == "rigid" {
        p.thorax.model = flapopt::params::ThoraxModel::Rigid;
    }
    let m = Model::new(&p).unwrap();
    let period = 1.0 / 25.0;
    let rate = 2.0 * std::f64::consts::PI * 25.0;
    let nm = Newmark::new(period, 400, rate * rate, 0.06);
    let mut st = Stats::default();
    let mut w = DofVec::zeros();
    let mut wd = DofVec::zeros();
    m.prescribe(&m.driver(0.0), &mut w, &mut wd, &mut DofVec::zeros());
    let mut s = nm.initial(&m, 0.0, &w, &wd, &mut st).unwrap().state;
    for k in 1..=2400 {
        let it0 = st.newton_iterations;
        match nm.step(&m, &s, &mut None, &mut st) {
            Ok(x) => {
                if k == 110 {
                    fdjac(
                        &m,
                        x.state.t,
                        &x.state.w,
                        &x.state.wd,
                        &x.state.wdd,
                        period / 400.0,
                    );
                }
                s = x.state;
                if k % 50 == 0 || st.newton_iterations - it0 > 8 {
                    println!(
                        "{k} it={} w={:.4?}",
                        st.newton_iterations - it0,
                        s.w.as_slice()
                    );
                }
            }
            Err(e) => {
                println!(
                    "{k} ERR {e:?} w={:.4?} wd={:.3?}",
                    s.w.as_slice(),
                    s.wd.as_slice()
                );
                fdjac(&m, s.t, &s.w, &s.wd, &s.wdd, period / 400.0);
                break;
            }
        }
    }
    println!("{st:?}");
}
#[allow(dead_code)]
pub fn fdjac(m: &Model, t: f64, w: &DofVec, wd: &DofVec, wdd: &DofVec, dt: f64) {
    use flapopt::physics::DofMat;
    let cq = 0.25 * dt * dt;
    let cv = 0.5 * dt;
    let d = m.driver(t);
    let s = m.iteration_matrix(w, wd, cq);
    let f0 = m.forces(&d, w, wd, wdd).residual;
    let mut j = DofMat::zeros();
    for i in 0..7 {
        let h = 1e-4 * (1.0 + wdd[i].abs()) * if i == 4 { 1e-4 } else { 1.0 };
        let mut a = *wdd;
        a[i] += h;
        let mut ww = *w;
        ww[i] += cq * h;
        let mut vv = *wd;
        vv[i] += cv * h;
        let f1 = m.forces(&d, &ww, &vv, &a).residual;
        j.set_column(i, &((f1 - f0) / h));
    }
    let e = s.lu().solve(&(j - s)).unwrap();
    println!("S^-1 (J-S) = {:.3e}", e);
    println!("eig {:?}", e.complex_eigenvalues().map(|c| c.norm()));
}

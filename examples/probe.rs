use flapopt::params::*;
fn main() {
    let mut p = flapopt::test_models::hawkmoth();
    let args: Vec<String> = std::env::args().collect();
    if args.len() > 1 && args[1] == "rigid" {
        p.thorax.model = ThoraxModel::Rigid;
    }
    if args.len() > 2 {
        p.wing.youngs_modulus_pa = args[2].parse().unwrap();
    }
    if args.len() > 3 {
        p.thorax.k_phi_nm_per_rad = args[3].parse().unwrap();
    }
    if args.len() > 4 && args[4] == "none" {
        p.numerics.acceleration = Acceleration::None;
    }
    let t = std::time::Instant::now();
    let r = flapopt::simulate(&p);
    println!("{:?}", t.elapsed());
    match r {
        Ok(r) => {
            let mut r2 = r.clone();
            r2.final_cycle = Default::default();
            println!("{:#?}", r2)
        }
        Err(e) => println!("ERR {e}"),
    }
}

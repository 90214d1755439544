use density::ks::{kolmogorov_q, ks_p_value};
use density::{
    ks_per_phase, ks_uniform_profile, ks_uniform_samples, DensityError, TruthAccumulator, TruthMode, Verdict,
};
use rand::{Rng, SeedableRng};

mod common;

#[test]
fn kolmogorov_distribution_values() {
    // Q(λ) = 1 − K(λ), K the Kolmogorov CDF: K(0.5) = 0.036055, K(1) = 0.730000, K(1.36) ≈ 0.95.
    assert!((kolmogorov_q(0.5) - (1.0 - 0.036055)).abs() < 1e-5);
    assert!((kolmogorov_q(1.0) - 0.269999).abs() < 1e-5);
    assert!((kolmogorov_q(1.3581) - 0.05).abs() < 1e-3);
    assert!((kolmogorov_q(2.0) - 6.7092e-4).abs() < 1e-7);
    // The two series agree where they switch.
    let series =
        |l: f64| 2.0 * (1..100).map(|j: i32| (-1f64).powi(j - 1) * (-2.0 * (j * j) as f64 * l * l).exp()).sum::<f64>();
    assert!((kolmogorov_q(1.17) - series(1.17)).abs() < 1e-12);
    assert_eq!(kolmogorov_q(0.0), 1.0);
    // Stephens' correction: λ = (√n + 0.12 + 0.11/√n)·D.
    assert_eq!(ks_p_value(0.1, 100.0), kolmogorov_q((10.0 + 0.12 + 0.011) * 0.1));
}

fn uniform(n: usize, rng: &mut impl Rng) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-16.0..16.0)).collect()
}

fn clustered(n: usize, rng: &mut impl Rng) -> Vec<f64> {
    (0..n).map(|_| (2.0 * common::gauss(rng)).clamp(-16.0, 16.0)).collect()
}

#[test]
fn homogeneous_samples_are_a_gas_at_the_nominal_rate() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let trials = 400;
    let mut rejected = 0;
    for _ in 0..trials {
        let t = ks_uniform_samples(&uniform(367, &mut rng), -16.0, 16.0, 0.05).unwrap();
        assert!(t.statistic < 0.12);
        rejected += (t.verdict == Verdict::Cluster) as usize;
    }
    // The false-cluster rate should be alpha = 5%: 20 ± 4.4 of 400.
    assert!((8..=34).contains(&rejected), "{rejected} of {trials} homogeneous samples called clusters");
}

#[test]
fn clustered_samples_are_a_cluster() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let t = ks_uniform_samples(&clustered(183, &mut rng), -16.0, 16.0, 0.05).unwrap();
    assert!(t.p_value < 1e-6, "{t:?}");
    assert_eq!(t.verdict, Verdict::Cluster);
    assert!(t.statistic > 0.3);
}

#[test]
fn profiles_per_phase() {
    // Phase 0 homogeneous, phase 1 clustered, as truth profiles of 367 rods on the paper's slices.
    let edges: Vec<f64> = (0..=18).map(|i| -16.0 + 1.7 * i as f64).chain([16.0]).collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut acc = TruthAccumulator::new(edges.clone(), TruthMode::Centres, 2, None).unwrap();
    let snap = |x: Vec<f64>| config::Snapshot {
        position: x.iter().map(|&x| [x * 1e-3, 0.0, 0.0]).collect(),
        axis: vec![[1.0, 0.0, 0.0]; x.len()],
        ..Default::default()
    };
    acc.add(0, &snap(uniform(367, &mut rng))).unwrap();
    acc.add(1, &snap(clustered(367, &mut rng))).unwrap();
    let p = acc.finish().unwrap();
    let ks = ks_per_phase(&p, 0.05).unwrap();
    let (gas, cluster) = (ks[0].unwrap(), ks[1].unwrap());
    assert_eq!(gas.n, 367.0);
    assert!(gas.p_value > 0.05 && gas.verdict == Verdict::Gas, "{gas:?}");
    assert!(cluster.p_value < 1e-6 && cluster.verdict == Verdict::Cluster, "{cluster:?}");
    // A flat profile has D = 0.
    let flat = ks_uniform_profile(&[1.0 / 32.0; 19], &edges, 100.0, 0.05).unwrap();
    assert!(flat.statistic < 1e-12 && flat.p_value == 1.0);
}

#[test]
fn ks_errors() {
    assert!(matches!(
        ks_uniform_samples(&[1.0], 0.0, 1.0, 1.5),
        Err(DensityError::InvalidParameter { name: "ks_alpha", .. })
    ));
    assert!(matches!(ks_uniform_samples(&[], 0.0, 1.0, 0.05), Err(DensityError::LengthMismatch { .. })));
    assert!(matches!(ks_uniform_samples(&[1.0], 1.0, 1.0, 0.05), Err(DensityError::EmptyRegion { .. })));
    assert!(matches!(
        ks_uniform_profile(&[1.0], &[0.0, 1.0, 2.0], 10.0, 0.05),
        Err(DensityError::LengthMismatch { .. })
    ));
    assert!(matches!(ks_uniform_profile(&[0.0], &[0.0, 1.0], 10.0, 0.05), Err(DensityError::InvalidParameter { .. })));
}

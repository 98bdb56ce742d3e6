//! Shared by the integration tests: the tiny grid every CLI test runs on.

/// The smoke profile, shrunk further so that each cold build takes seconds.
pub const TINY: [&str; 7] = [
    "--profile=smoke",
    "--set=study.frequency_max_hz=300.0",
    "--set=study.speeds_kmh=[350.0]",
    "--set=study.bays_per_roughness_period=[1]",
    "--set=track.numerics.plot_speeds_kmh=[0.0]",
    "--set=track.numerics.plot_points=6",
    "--set=track.numerics.decay_points_per_band=1",
];

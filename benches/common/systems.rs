// The benchmark systems as attribute text, shared by benches/derivation.rs and
// examples/derivation_timing.rs (`include!`d, not a module); scripts/compare_derivation.py
// builds the same systems.

/// `chain_N`: T = Σ m/2 ẋᵢ², V = Σ k/2 (xᵢ − xᵢ₋₁)², D = Σ c/2 (ẋᵢ − ẋᵢ₋₁)², x₀ = 0.
fn chain(n: usize) -> String {
    let coordinates: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
    let kinetic: Vec<String> = (1..=n)
        .map(|i| format!("m / 2.0 * dot(x{i}).powi(2)"))
        .collect();
    let potential: Vec<String> = (1..=n)
        .map(|i| {
            if i == 1 {
                "k / 2.0 * x1.powi(2)".to_string()
            } else {
                format!("k / 2.0 * (x{i} - x{}).powi(2)", i - 1)
            }
        })
        .collect();
    let dissipation: Vec<String> = (1..=n)
        .map(|i| {
            if i == 1 {
                "c / 2.0 * dot(x1).powi(2)".to_string()
            } else {
                format!("c / 2.0 * (dot(x{i}) - dot(x{})).powi(2)", i - 1)
            }
        })
        .collect();
    format!(
        "coordinates({}), kinetic = {}, potential = {}, dissipation = {}",
        coordinates.join(", "),
        kinetic.join(" + "),
        potential.join(" + "),
        dissipation.join(" + ")
    )
}

/// `pendulum_N`: xᵢ = Σⱼ≤ᵢ l sin θⱼ, yᵢ = −Σⱼ≤ᵢ l cos θⱼ, T = Σ m/2 (ẋᵢ² + ẏᵢ²), V = Σ m g yᵢ.
fn pendulum(n: usize) -> String {
    let coordinates: Vec<String> = (1..=n).map(|i| format!("th{i}")).collect();
    let sum = |i: usize, f: &dyn Fn(usize) -> String| -> String {
        (1..=i).map(f).collect::<Vec<_>>().join(" + ")
    };
    let kinetic: Vec<String> = (1..=n)
        .map(|i| {
            let vx = sum(i, &|j| format!("l * th{j}.cos() * dot(th{j})"));
            let vy = sum(i, &|j| format!("l * th{j}.sin() * dot(th{j})"));
            format!("m / 2.0 * (({vx}).powi(2) + ({vy}).powi(2))")
        })
        .collect();
    // V = Σᵢ m g yᵢ = −Σᵢ m g (Σⱼ≤ᵢ l cos θⱼ).
    let potential: Vec<String> = (1..=n)
        .map(|i| format!("m * g * ({})", sum(i, &|j| format!("l * th{j}.cos()"))))
        .collect();
    format!(
        "coordinates({}), kinetic = {}, potential = -({})",
        coordinates.join(", "),
        kinetic.join(" + "),
        potential.join(" + ")
    )
}

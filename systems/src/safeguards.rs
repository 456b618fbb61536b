//! What the safeguards did in a run, for people: which acted, how often and on how many
//! columns, and when that was enough to say so at the end of the run.

use swesph_engine::resources::Safeguards;

/// A safeguard that acted on more than this fraction of the fluid columns is reported at
/// the end of a run; the contact's last resort and an unconverged density solve are
/// reported whenever they act, since the state they leave does not satisfy the model.
pub const NOTABLE_FRACTION: f64 = 0.01;

/// People's names of the counts of [`Safeguards::counts`].
fn name(key: &str) -> &'static str {
    match key {
        "wall_contact" => "wall contact",
        "wall_contact_reset" => "wall contact reset (back to the step's start, at rest)",
        "density_limit" => "density solve held at a factor 2 of its warm start",
        "density_unconverged" => "density solve unconverged",
        "warm_start_limit" => "warm start held to 10 %",
        "h_cap" => "h at its cap",
        _ => "alpha = 1 with no neighbour in the support",
    }
}

/// Short names, for a table cell.
fn short(key: &str) -> &'static str {
    match key {
        "wall_contact" => "contact",
        "wall_contact_reset" => "reset",
        "density_limit" => "ρ limit",
        "density_unconverged" => "unconverged",
        "warm_start_limit" => "warm start",
        "h_cap" => "h cap",
        _ => "isolated",
    }
}

/// Every safeguard that acted, "NAME T times on C columns", with what the contact
/// removed; None where none acted.
pub fn describe(s: &Safeguards) -> Option<String> {
    let acted: Vec<String> = (s.counts().into_iter())
        .filter(|(_, c)| c.times > 0)
        .map(|(key, c)| {
            let mut part = format!("{} {} times on {} columns", name(key), c.times, c.columns);
            if key == "wall_contact" {
                part += &format!(
                    " (removing {:.4} kg m/s of momentum, {:.4} J of kinetic energy)",
                    s.contact_momentum_removed, s.contact_energy_removed
                );
            }
            part
        })
        .collect();
    (!acted.is_empty()).then(|| acted.join("; "))
}

/// The compact form, for a table cell: "contact 232/58 (9.2 J), ρ limit 6/3", or "none".
pub fn cell(s: &Safeguards) -> String {
    let acted: Vec<String> = (s.counts().into_iter())
        .filter(|(_, c)| c.times > 0)
        .map(|(key, c)| match key {
            "wall_contact" => format!(
                "contact {}/{} ({:.3} J)",
                c.times, c.columns, s.contact_energy_removed
            ),
            _ => format!("{} {}/{}", short(key), c.times, c.columns),
        })
        .collect();
    if acted.is_empty() {
        "none".into()
    } else {
        acted.join(", ")
    }
}

/// The safeguards that acted enough to say so ([`NOTABLE_FRACTION`]), one line each.
pub fn notable(s: &Safeguards, fluid_columns: usize) -> Vec<String> {
    let always = ["wall_contact_reset", "density_unconverged"];
    (s.counts().into_iter())
        .filter(|(key, c)| {
            c.columns as f64 > NOTABLE_FRACTION * fluid_columns as f64
                || (always.contains(key) && c.times > 0)
        })
        .map(|(key, c)| {
            format!(
                "the safeguard \"{}\" acted {} times on {} of the {fluid_columns} columns ({:.1} %): the model does not hold where it acts",
                name(key),
                c.times,
                c.columns,
                100.0 * c.columns as f64 / fluid_columns.max(1) as f64
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph_engine::resources::SafeguardCount;

    #[test]
    fn acting_safeguards_are_named_and_large_ones_reported() {
        let none = Safeguards::default();
        assert_eq!(describe(&none), None);
        assert_eq!(cell(&none), "none");
        assert!(notable(&none, 100).is_empty());
        let some = Safeguards {
            wall_contact: SafeguardCount {
                times: 232,
                columns: 58,
            },
            contact_energy_removed: 9.2,
            density_limit: SafeguardCount {
                times: 6,
                columns: 3,
            },
            ..Default::default()
        };
        assert_eq!(cell(&some), "contact 232/58 (9.200 J), ρ limit 6/3");
        assert!(
            describe(&some)
                .unwrap()
                .starts_with("wall contact 232 times on 58 columns")
        );
        // 58 of 1000 columns is over 1 %, 3 is not.
        let large = notable(&some, 1000);
        assert_eq!(large.len(), 1, "{large:?}");
        assert!(
            large[0].contains("\"wall contact\" acted 232 times on 58 of the 1000 columns (5.8 %)")
        );
        let reset = Safeguards {
            wall_contact_reset: SafeguardCount {
                times: 1,
                columns: 1,
            },
            ..Default::default()
        };
        assert_eq!(notable(&reset, 1_000_000).len(), 1);
    }
}

//! The README's library example, as written there, compiles and does what it says.

use ridematch::generate::{generate_batch, BatchConfig, DemandModel, OdSampler};
use ridematch::matching::{by_name, solve, Settings};
use ridematch::network::{downtown, TravelTimes};
use std::sync::Arc;

#[test]
fn readme_library_example() -> Result<(), ridematch::Error> {
    let net = downtown();
    let oracle = Arc::new(TravelTimes::free_flow(&net)?);
    let sampler = OdSampler::new(&net, &oracle, &DemandModel::Uniform)?;
    let inst = generate_batch(
        "downtown",
        &oracle,
        &sampler,
        &BatchConfig { vehicles: 20, requests: 30, ..Default::default() },
    )?;
    let matcher = by_name("gmomatch", &Settings::parse(&["merge_weight=savings"])?)?;
    let sol = solve(matcher.as_ref(), &inst)?; // verified by the checker
    println!("{} of {} served", sol.served_count, inst.pool().len());
    assert!(sol.verified);
    assert!(sol.served_count > 0 && sol.served_count <= inst.pool().len());
    Ok(())
}

//! Benchmark kernels of `raildyn-scaling` (issue 2).

use super::Kernel;
use anyhow::Result;
use raildyn::scaling::{Direction, Parameter, ParameterSet, Quantity, SimilarityFactors};
use std::hint::black_box;

/// `scaling/factors`: the DLR factor table and defect; `scaling/params-1000`: a 1000-parameter
/// set scaled full → model.
pub(super) fn kernels() -> Result<Vec<Kernel>> {
    let dlr = SimilarityFactors::dlr(5.0, 0.5)?;
    // A 1000-parameter set cycling through every quantity, values spread over decades.
    let parameters = (0..1000)
        .map(|i| {
            let q = Quantity::ALL[i % Quantity::ALL.len()];
            Parameter::new(format!("p{i}"), q, 1.0 + f64::from(i as u32) * 37.5)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let set = ParameterSet::new(parameters)?;
    Ok(vec![
        Kernel {
            name: "scaling/factors",
            bytes: None,
            run: Box::new(move || {
                let f = SimilarityFactors::dlr(black_box(5.0), black_box(0.5));
                if let Ok(f) = f {
                    black_box((f.table(), f.similarity()));
                }
            }),
        },
        Kernel {
            name: "scaling/params-1000",
            bytes: None,
            run: Box::new(move || {
                black_box(set.scale(black_box(&dlr), Direction::ToModel));
            }),
        },
    ])
}

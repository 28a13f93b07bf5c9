//! The compressions `delta = w_L - w_U` and their rates of chosen
//! connections, all at once: `delta = D q + r(t)`, `delta' = D q' + r'(t)`,
//! with `D` the connections' lower rows minus their upper rows (one dense
//! product for all of them) and `r` the terrain elevation under a ground
//! end (m; its rate m/s). Equal to each connection's
//! [`crate::elements::Kinematics::delta`] and `delta_dot` up to rounding
//! (the sums are taken in another order); for statistics over a run's
//! samples (`ridelab_study::element_levels`), where it replaces one
//! kinematics evaluation per connection and sample.

use crate::assembly::{Assembly, End, Inputs};
use crate::solver::dense::Dense;

/// `delta = D q + r(t)` of a set of connections (module docs).
#[derive(Debug, Clone)]
pub struct Compressions {
    /// Lower rows minus upper rows, one row per connection, a column per DOF.
    d: Dense,
    /// (row in `d`, connection index) of the ground ends.
    ground: Vec<(usize, usize)>,
    n_dof: usize,
}

impl Compressions {
    /// For the connections `connections` (indices into
    /// [`Assembly::connections`]), in that order.
    pub fn new(asm: &Assembly, connections: &[usize]) -> Self {
        let n = asm.n_dof();
        let mut m = faer::Mat::<f64>::zeros(connections.len(), n);
        let mut ground = Vec::new();
        for (k, &ci) in connections.iter().enumerate() {
            let c = &asm.connections[ci];
            for (j, cj) in c.upper.terms() {
                m[(k, j)] -= cj;
            }
            match &c.lower {
                End::Body(r) => r.terms().for_each(|(j, cj)| m[(k, j)] += cj),
                End::Terrain { .. } => ground.push((k, ci)),
            }
        }
        Self { d: Dense::from_mat(&m), ground, n_dof: n }
    }

    /// Writes the compressions (m or rad) into `delta` and their rates
    /// into `rate` at time `t` (s) and model state `y`. Does not allocate.
    pub fn eval(
        &self,
        asm: &Assembly,
        t: f64,
        y: &[f64],
        inputs: &Inputs,
        delta: &mut [f64],
        rate: &mut [f64],
    ) {
        let n = self.n_dof;
        delta.iter_mut().for_each(|v| *v = 0.0);
        rate.iter_mut().for_each(|v| *v = 0.0);
        self.d.mul_add(&y[..n], delta);
        self.d.mul_add(&y[n..2 * n], rate);
        for &(k, ci) in &self.ground {
            if let Some((r, r_dot)) = asm.ground_input(ci, t, inputs) {
                delta[k] += r;
                rate[k] += r_dot;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets::by_name;
    use crate::VehicleFile;

    /// Equal to every connection's own kinematics on the preset (a state
    /// off equilibrium, on a rough profile).
    #[test]
    fn equal_to_each_connections_kinematics() {
        let v = by_name("jiao2020").unwrap();
        let asm = Assembly::new(&v, Some("hpi"), &VehicleFile::preset_label("jiao2020")).unwrap();
        let (lo, hi) = asm.terrain_range_m(0.83, 2.0).unwrap();
        let profile =
            ridelab_terrain::Terrain::from(ridelab_terrain::generate(&v.default_terrain(), lo, hi).unwrap());
        let inputs = Inputs { terrain: Some(&profile), speed_m_per_s: 0.83, loads_on: true };
        let y: Vec<f64> = (0..asm.n_state()).map(|i| 0.01 * ((i * 7) as f64).sin()).collect();
        let all: Vec<usize> = (0..asm.connections.len()).collect();
        let c = Compressions::new(&asm, &all);
        let (mut delta, mut rate) = (vec![0.0; all.len()], vec![0.0; all.len()]);
        for t in [0.0, 0.3, 1.7] {
            c.eval(&asm, t, &y, &inputs, &mut delta, &mut rate);
            for &ci in &all {
                let k = asm.connection_kinematics(ci, t, &y, &inputs);
                assert!((delta[ci] - k.delta()).abs() < 1e-15, "{}: delta", asm.connections[ci].name);
                assert!((rate[ci] - k.delta_dot()).abs() < 1e-15, "{}: rate", asm.connections[ci].name);
            }
        }
    }
}

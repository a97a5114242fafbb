//! An orbit given as samples: one period of a simulated trajectory, or of a CSV file.

/// Samples (tᵢ, xᵢ) of one period, t increasing; the period is t_last − t_first.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
}

fn distance_between(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

impl Orbit {
    /// Why these samples cannot be one period of a field with `n` states, if they cannot.
    pub fn check(&self, n: usize) -> Result<(), String> {
        if self.times.len() < 4 || self.times.len() != self.states.len() {
            return Err(format!(
                "an orbit needs at least 4 samples, each with a time and a state; got {} times \
                 and {} states",
                self.times.len(),
                self.states.len()
            ));
        }
        if let Some(i) = self.states.iter().position(|x| x.len() != n) {
            return Err(format!(
                "sample {} has {} states, the field {n}",
                i + 1,
                self.states[i].len()
            ));
        }
        if let Some(i) = self.times.iter().position(|t| !t.is_finite()) {
            return Err(format!("sample {} has a time that is not finite", i + 1));
        }
        if let Some(i) = (1..self.times.len())
            .find(|&i| self.times[i] <= self.times[i - 1] || !self.times[i].is_finite())
        {
            return Err(format!(
                "the times must increase: sample {} is at t = {} after t = {}",
                i + 1,
                self.times[i],
                self.times[i - 1]
            ));
        }
        if let Some(i) = self
            .states
            .iter()
            .position(|x| x.iter().any(|v| !v.is_finite()))
        {
            return Err(format!("sample {} has a state that is not finite", i + 1));
        }
        Ok(())
    }

    pub fn period(&self) -> f64 {
        self.times[self.times.len() - 1] - self.times[0]
    }

    /// The samples of the first 1/k of the orbit (from its first time to a period over k).
    pub fn fraction(&self, k: usize) -> Orbit {
        let end = self.times[0] + self.period() / k as f64;
        let last = self.times.partition_point(|t| *t < end);
        let mut times = self.times[..last].to_vec();
        let mut states = self.states[..last].to_vec();
        times.push(end);
        states.push(self.at_fraction(1.0 / k as f64));
        Orbit { times, states }
    }

    /// The state at the fraction s ∈ [0, 1] of the period, by linear interpolation.
    pub fn at_fraction(&self, s: f64) -> Vec<f64> {
        let t = self.times[0] + s.clamp(0.0, 1.0) * self.period();
        let i = match self.times.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(i) => return self.states[i].clone(),
            Err(i) => i.clamp(1, self.times.len() - 1),
        };
        let (t0, t1) = (self.times[i - 1], self.times[i]);
        let w = (t - t0) / (t1 - t0);
        self.states[i - 1]
            .iter()
            .zip(&self.states[i])
            .map(|(a, b)| a + w * (b - a))
            .collect()
    }

    /// The last period of a trajectory that has settled on a cycle: from the most recent time
    /// before the end where the trajectory came back to its final state (a local minimum of
    /// the distance, below 2% of the farthest it went since), to the
    /// end. An error says why where there is no such return (not yet periodic, or an
    /// equilibrium).
    pub fn last_period(times: &[f64], states: &[Vec<f64>]) -> Result<Orbit, String> {
        let all = Orbit {
            times: times.to_vec(),
            states: states.to_vec(),
        };
        let n = states.first().map_or(0, Vec::len);
        all.check(n)?;
        let end = &states[states.len() - 1];
        let distance = |x: &Vec<f64>| {
            x.iter()
                .zip(end)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt()
        };
        let d: Vec<f64> = states.iter().map(distance).collect();
        // Walking back from the end: the farthest the trajectory has been so far is the
        // orbit's size once it has come back. A return is a local minimum of the distance
        // within 2% of that size, or within the sampling's own resolution (half the distance
        // between the neighbouring samples: a coarse sampling steps over the exact return).
        let mut far = 0.0f64;
        for i in (1..states.len() - 1).rev() {
            far = far.max(d[i]);
            let resolution = 0.5 * distance_between(&states[i - 1], &states[i + 1]);
            if far > 0.0
                && d[i] <= 0.02 * far + resolution
                && d[i] <= d[i - 1]
                && d[i] <= d[i + 1]
                && far > 2.0 * (0.02 * far + resolution)
            {
                return Ok(Orbit {
                    times: times[i..].to_vec(),
                    states: states[i..].to_vec(),
                });
            }
        }
        if far == 0.0 {
            return Err("the trajectory does not move: an equilibrium, not a cycle".into());
        }
        Err(
            "the trajectory never returns to its final state: it has not settled on a cycle \
             (simulate longer, or give one period of the orbit)"
                .into(),
        )
    }
}

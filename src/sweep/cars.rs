//! The static solution and the stiffest linearisation of each distinct car of a sweep, solved
//! once and shared by the variants that drive it.
//!
//! A map over the excitation (amplitude by frequency) has one car for all its variants. Solving
//! its static equilibrium (three times per variant) and the eigenvalues of its stiffest
//! linearisation for each of the 4,096 variants of `sweeps/bench-nonlinear-map.toml` was most
//! of the 0.19 s that setting them up took on one thread. The cache holds the first
//! [`CAR_CACHE_SIZE`] distinct cars; a sweep over the car's own parameters solves every
//! variant, as before (a miss costs a few comparisons).

use super::timestep::{self, Stiffest};
use crate::model::{ModelError, QuarterCar, System};
use std::sync::{Arc, Mutex};

/// Distinct cars kept.
pub const CAR_CACHE_SIZE: usize = 16;

/// A car about static equilibrium and its stiffest linearisation.
#[derive(Debug)]
pub struct Solved {
    /// The car about static equilibrium.
    pub system: System<f64>,
    /// Its stiffest linearisation (the time-step check).
    pub stiffest: Stiffest,
}

/// Solved cars, shared across threads.
#[derive(Debug, Default)]
pub struct CarCache {
    cars: Mutex<Vec<(QuarterCar, Arc<Solved>)>>,
}

impl Clone for CarCache {
    /// An empty cache (a clone of the file may be edited).
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl CarCache {
    /// The solution of `car`: cached, or solved now (and cached while there is room).
    pub fn solve(&self, car: &QuarterCar) -> Result<Arc<Solved>, ModelError> {
        if let Some(s) = self.find(car) {
            return Ok(s);
        }
        let system = car.system()?;
        let stiffest = timestep::stiffest(car, &system);
        let s = Arc::new(Solved { system, stiffest });
        let mut cars = self.cars.lock().unwrap_or_else(|e| e.into_inner());
        if cars.len() < CAR_CACHE_SIZE && !cars.iter().any(|(c, _)| c == car) {
            cars.push((car.clone(), s.clone()));
        }
        Ok(s)
    }

    fn find(&self, car: &QuarterCar) -> Option<Arc<Solved>> {
        let cars = self.cars.lock().unwrap_or_else(|e| e.into_inner());
        cars.iter().find(|(c, _)| c == car).map(|(_, s)| s.clone())
    }

    /// Cars held.
    pub fn len(&self) -> usize {
        self.cars.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// True if no car is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

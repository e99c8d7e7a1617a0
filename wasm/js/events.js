// Builds the plain event objects of `Simulation.advance` from numbers (faster than JSON).
// Part of the biped-wasm package (wasm-bindgen copies it into pkg/snippets/).
// The failure kind and cause arrive as the core's names (FailureKind::name, FailureCause::name).

export function heelStrikeEvent(time, step, omegaDv, phiAct, drop, stanceRate, stepLength, stepDuration, contactX,
  contactY, hipX, hipY, scuffDepth, frictionNeeded) {
  return { type: 'heelStrike', time, step, omegaDv, phiAct, drop, stanceRate, stepLength, stepDuration, contactX,
    contactY, hipX, hipY, scuffDepth, frictionNeeded };
}

export function fallEvent(time, kind, cause, stanceAngle, stanceRate) {
  return { type: 'fall', time, kind, cause, stanceAngle, stanceRate };
}

// A trial end carries the core's TrialSummary with its serde (snake_case) names, as trials() does.
export function trialEndEvent(index, drop, steps, averageReward, failure, converged) {
  return { type: 'trialEnd', index, drop, steps, average_reward: averageReward, failure: failure ?? null, converged };
}

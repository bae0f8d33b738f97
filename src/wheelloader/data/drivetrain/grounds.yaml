# Ground types for the traction model. mu(s) = mu_max (1 - exp(-c s)) with the slip
# shape c = 7.5 of the Brixius (1987) / ASABE D497 gross-traction equation and the level
# mu_max from the rubber-tyre traction coefficients compiled by Noon (1994). Rolling
# resistance R/W = 0.02 + 0.015 per inch of tyre penetration (same references); the penetration is the design assumption named below.
gravel:
  description: loose gravel / dirt surface
  source: "mu_max 0.35: Noon (1994) gravel/dirt road; c 7.5: Brixius (1987), ASABE D497; rolling 0.035: 2 % + 1.5 %/inch at 1 inch penetration (designed penetration)"
  traction: {model: brixius, mu_max: 0.35, shape: 7.5}
  rolling_resistance: 0.035
broken_rock:
  description: dry crushed-stone / blasted-rock quarry floor
  source: "mu_max 0.65: Noon (1994) crushed stone dry 0.60-0.70 (mid value); c 7.5: Brixius (1987), ASABE D497; rolling 0.0275: 2 % + 1.5 %/inch at 0.5 inch penetration (designed penetration)"
  traction: {model: brixius, mu_max: 0.65, shape: 7.5}
  rolling_resistance: 0.0275
ore_pile:
  description: loose, moist material spilled at the toe of an ore pile
  source: "mu_max 0.60: Noon (1994) loose moist dirt 0.60-0.65 (lower bound, spilled ore treated as loose moist fill); c 7.5: Brixius (1987), ASABE D497; rolling 0.05: 2 % + 1.5 %/inch at 2 inch penetration (designed penetration)"
  traction: {model: brixius, mu_max: 0.60, shape: 7.5}
  rolling_resistance: 0.05

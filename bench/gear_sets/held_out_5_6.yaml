# A gear set the verdict's thresholds were never chosen on, made up to check them away from
# the bundled sets: the rig (config/rig.yaml) with a 5-planet first stage and a 6-planet
# second stage, every other parameter the rig's (masses and inertias included, so it is a
# test of the analyser, not a design).
# Stage 1 22/68/23 ((22 + 68)/5 = 18; neighbours clear: 45 sin 36 deg = 26.5 > 25):
# k = mod(22 l, 5) = 2, 4, 1, 3, 0: TS TE TE TS TS, RS RS RS RS RE.
# Stage 2 35/67/16 ((35 + 67)/6 = 17; 51 sin 30 deg = 25.5 > 18): k = mod(35 l, 6) =
# 5, 4, 3, 2, 1, 0: TE TS TS TS TE TS, RE at l = 6.
# Mesh values from ISO 6336-1 (Method B) for these tooth counts
# (planetary_ros.gears.geometry.iso6336_mesh_stiffness, module 3 mm, b 25 mm).
base: rig
name: held_out_5_6
description: The rig with 5 planets (22/68/23) in stage 1 and 6 planets (35/67/16) in stage 2
stages:
  - planets: 5
    sun: {teeth: 22}
    ring: {teeth: 68}
    planet: {teeth: 23}
    sun_mesh: {stiffness_mean_n_per_m: 4.29e8, stiffness_peak_to_peak_n_per_m: 2.23e8, contact_ratio: 1.586}
    ring_mesh: {stiffness_mean_n_per_m: 6.15e8, stiffness_peak_to_peak_n_per_m: 2.71e8, contact_ratio: 1.937}
  - planets: 6
    sun: {teeth: 35}
    ring: {teeth: 67}
    planet: {teeth: 16}
    sun_mesh: {stiffness_mean_n_per_m: 4.16e8, stiffness_peak_to_peak_n_per_m: 2.16e8, contact_ratio: 1.593}
    ring_mesh: {stiffness_mean_n_per_m: 5.72e8, stiffness_peak_to_peak_n_per_m: 2.57e8, contact_ratio: 1.894}

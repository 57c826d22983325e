# A gear set the verdict's thresholds were never chosen on, made up to check them away from
# the bundled sets: the rig (config/rig.yaml) with a 6-planet first stage and a 3-planet
# second stage, every other parameter the rig's (masses and inertias included, so it is a
# test of the analyser, not a design).
# Stage 1 43/83/20 ((43 + 83)/6 = 21; neighbours clear: 63 sin 30 deg = 31.5 > 22):
# k = mod(43 l, 6) = l mod 6, so TE at l = 1, 5, 7, 11, RE at l = 6, 12.
# Stage 2 22/74/26 ((22 + 74)/3 = 32): k = mod(22 l, 3) = 1, 2, 0: TE TE TS, RS RS RE.
# Mesh values from ISO 6336-1 (Method B) for these tooth counts
# (planetary_ros.gears.geometry.iso6336_mesh_stiffness, module 3 mm, b 25 mm).
base: rig
name: held_out_6_3
description: The rig with 6 planets (43/83/20) in stage 1 and 3 planets (22/74/26) in stage 2
stages:
  - planets: 6
    sun: {teeth: 43}
    ring: {teeth: 83}
    planet: {teeth: 20}
    sun_mesh: {stiffness_mean_n_per_m: 4.53e8, stiffness_peak_to_peak_n_per_m: 2.29e8, contact_ratio: 1.642}
    ring_mesh: {stiffness_mean_n_per_m: 5.90e8, stiffness_peak_to_peak_n_per_m: 2.66e8, contact_ratio: 1.884}
  - planets: 3
    sun: {teeth: 22}
    ring: {teeth: 74}
    planet: {teeth: 26}
    sun_mesh: {stiffness_mean_n_per_m: 4.40e8, stiffness_peak_to_peak_n_per_m: 2.28e8, contact_ratio: 1.601}
    ring_mesh: {stiffness_mean_n_per_m: 6.23e8, stiffness_peak_to_peak_n_per_m: 2.75e8, contact_ratio: 1.935}

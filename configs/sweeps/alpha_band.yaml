# The creep law's uncertainty band on the paper's plate (case 4.1): the ORNL 304H rate factor
# alpha at 0.1, 1 (best estimate) and 10, the mean axial creep strain gathered at 1, 10, 100
# and 1000 h. The three points share generate, neighbors and preload (alpha is read only by
# the creep stage): those run once, in the workflow's cache.
#
#   target/release/mpscreep sweep configs/sweeps/alpha_band.yaml --emit runs/sweeps/alpha_band
#   snakemake -s runs/sweeps/alpha_band/Snakefile --cores 2
#
# docs/sweeps.md describes every key.
version: 1
base: ../creep_plate_650C.yaml
set:
  particles.spacing: 0.0025      # 20 x 40 particles instead of 50 x 100, for a quick study
axes:
  - key: material.creep.alpha
    values: [0.1, 1, 10]
gather:
  - name: creep_strain           # the creep curve of each point
    history: strain_creep_axial_mean
    at: [1, 10, 100, 1000]       # h (output times of the base scene)
  - name: final_creep_strain
    final: strain_creep_axial_mean
  - name: peak_von_mises         # largest von Mises stress of any particle over the march
    max: stress_von_mises_max
  - name: von_mises_field_max    # the same read from the field at 1000 h
    field_max: von_mises
    at: 1000

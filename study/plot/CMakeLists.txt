# study/plot: figures through gnuplot (data, script, png/svg), the study's figures.
accelbench_library(study_plot PUBLIC_DEPS accelbench::study_io accelbench::study_sys accelbench::model
  PRIVATE_DEPS accelbench::calib fmt::fmt)

# study/sys: atomic writes, the subprocess runner, quoting, text helpers, progress, version.
accelbench_library(study_sys PUBLIC_DEPS accelbench::model PRIVATE_DEPS fmt::fmt)
target_compile_definitions(accelbench_study_sys PRIVATE ACCELBENCH_VERSION="${PROJECT_VERSION}")

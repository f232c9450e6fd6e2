# Benchmarks that span several components (per-component benchmarks sit in
# their folders); all of them end up in build/bin/swarmsight_bench.
if(SWARMSIGHT_WITH_DDS)
  swarmsight_add_bench(SOURCES runtime_bench.cpp LIBS swarmsight_runtime)
endif()

# bench/ -- Google Benchmark suites (design.md Sec. 9). One executable, blunt_bench:
#   BM_HexForce, BM_Assembly, BM_Integrate, BM_WholeCycle, each over elements x threads;
#   BM_MaterialUpdate and BM_MaterialCycle per material model (37 000 elements);
#   BM_ContactCycle (two blocks in node-to-segment contact); BM_ShellForce (the shell pass).
# Run them with scripts/bench.sh (JSON into bench/results/, dashboard into bench/).
find_package(benchmark REQUIRED)

add_executable(blunt_bench
  bench_main.cpp
  bench_alloc.cpp
  bench_common.cpp
  bench_passes.cpp
  bench_cycle.cpp
  bench_materials.cpp
  bench_contact.cpp
  bench_sph.cpp
  bench_io.cpp
  bench_thorax.cpp
  bench_shells.cpp)
target_link_libraries(blunt_bench PRIVATE blunt::io blunt::scenes blunt::engine benchmark::benchmark xsimd)
# bench_main.cpp includes engine/simd.hpp (xsimd) for the SIMD width it records; GCC 12 warns
# inside its AVX-512 headers there (see the top-level CMakeLists.txt).
set_source_files_properties(bench_main.cpp PROPERTIES COMPILE_OPTIONS "${BLUNT_SIMD_WARNING_FIXES}")

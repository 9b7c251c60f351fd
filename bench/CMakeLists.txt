# Benchmarks: run by hand (not timed tests). See bench/README.md.
add_executable(granmix_bench_steady_state steady_state_bench.cpp)
target_link_libraries(granmix_bench_steady_state PRIVATE granmix::theory benchmark::benchmark)
granmix_set_warnings(granmix_bench_steady_state)
add_executable(granmix_bench_sampler sampler_bench.cpp)
target_link_libraries(granmix_bench_sampler PRIVATE granmix::sim)
granmix_set_warnings(granmix_bench_sampler)

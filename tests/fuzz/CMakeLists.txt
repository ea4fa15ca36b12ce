# One libFuzzer target per reader of outside data; its seeds are in
# corpus/<target>/ (.ci/fuzz-smoke runs every target that has a corpus).
# Each catches cdf_mppi::Error, the library's report of bad input; anything
# else (a crash, a sanitizer report, a leak, a hang, another exception) is a
# finding.
foreach(target fuzz_urdf fuzz_srdf fuzz_scene fuzz_moveit_scene fuzz_moveit_scene_text
               fuzz_contact_library)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE cdf_mppi)
  target_compile_options(${target} PRIVATE
    -fsanitize=fuzzer ${CDF_MPPI_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

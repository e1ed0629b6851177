# Warnings are on for every target of the project; third-party headers are
# included as SYSTEM so their warnings do not drown ours.
function(saae_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local>
                                           -Wno-missing-field-initializers
                                           # GCC 12 warns falsely inside std::string (PR105329) and
                                           # inside its own AVX-512 intrinsics once Eigen inlines them.
                                           $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-maybe-uninitialized>)
endfunction()

# Optimisation flags shared by all targets. Never -ffast-math: the model
# relies on NaN checks and on reproducible float32 arithmetic.
function(saae_optimise target)
  if(SAAE_NATIVE AND NOT SAAE_FUZZ)
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-march=native>)
  endif()
endfunction()

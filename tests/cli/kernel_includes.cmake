# Every #include in kernels/ must be Kokkos, another kernels/ header, the C++ standard library, or the
# compiler's own SIMD intrinsics header (immintrin.h: part of the compiler, not a library).
file(GLOB_RECURSE headers ${DIR}/*.hpp)
foreach(h ${headers})
  file(STRINGS ${h} includes REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${includes})
    if(line MATCHES "[<\"]([^>\"]+)[>\"]")
      set(inc ${CMAKE_MATCH_1})
      if(NOT inc MATCHES "^(Kokkos_|kdem/)" AND NOT inc MATCHES "^[a-z_]+$" AND NOT inc STREQUAL "immintrin.h")
        message(FATAL_ERROR "${h}: includes ${inc}; kernels/ may include only Kokkos, kdem/ kernels, the standard library and immintrin.h")
      endif()
    endif()
  endforeach()
endforeach()

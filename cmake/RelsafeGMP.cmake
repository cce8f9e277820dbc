# GMP's C and C++ libraries as the imported targets GMP::gmp and GMP::gmpxx (Debian's libgmp-dev ships no CMake
# package). Included by the build (certify/check, relsafe::proofcheck) and by the installed relsafeConfig.cmake, so
# that a consumer of relsafe::proofcheck finds GMP the same way.
if(NOT TARGET GMP::gmpxx)
  find_path(RELSAFE_GMPXX_INCLUDE_DIR gmpxx.h REQUIRED)
  find_library(RELSAFE_GMP_LIBRARY gmp REQUIRED)
  find_library(RELSAFE_GMPXX_LIBRARY gmpxx REQUIRED)
  add_library(GMP::gmp UNKNOWN IMPORTED)
  set_target_properties(GMP::gmp PROPERTIES IMPORTED_LOCATION "${RELSAFE_GMP_LIBRARY}"
                                             INTERFACE_INCLUDE_DIRECTORIES "${RELSAFE_GMPXX_INCLUDE_DIR}")
  add_library(GMP::gmpxx UNKNOWN IMPORTED)
  set_target_properties(GMP::gmpxx PROPERTIES IMPORTED_LOCATION "${RELSAFE_GMPXX_LIBRARY}" INTERFACE_LINK_LIBRARIES GMP::gmp)
endif()

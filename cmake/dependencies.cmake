# Debian 12 packages (see ../shared/DEBIAN-NOTES.md for how each is found).
find_package(PkgConfig REQUIRED)
find_package(fmt REQUIRED)
find_package(box2d REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# libzip's CMake config names a zipcmp binary the -dev package lacks: use pkg-config.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
pkg_check_modules(Z3 REQUIRED IMPORTED_TARGET z3)
pkg_check_modules(CBC REQUIRED IMPORTED_TARGET cbc)
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF)  # capital MF
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # mechfab serve
# Header-only and heavy: only src/geometry/cgal_adapter.cpp includes it.
find_package(CGAL REQUIRED)
# zlib (a dependency of libzip) deflates the PNG figures: src/io/png_io.cpp only.
find_package(ZLIB REQUIRED)
if(NOT MECHFAB_FUZZ)
  find_package(CLI11 REQUIRED)
endif()
# Chassis FEM: Eigen and CHOLMOD, only in src/chassis/cholmod_adapter.cpp. SuiteSparse 5.12 has
# no CMake config: find the libraries by name (headers in /usr/include/suitesparse).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(mechfab_cholmod INTERFACE)
target_include_directories(mechfab_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(mechfab_cholmod INTERFACE Eigen3::Eigen ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

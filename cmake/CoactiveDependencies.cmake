# Third-party packages, all from Debian 12 (see scripts/install-deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(dlib REQUIRED)
find_package(Threads REQUIRED)

# KDL's package exports the plain library name; wrap it in a target.
add_library(coactive_kdl INTERFACE)
target_include_directories(coactive_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(coactive_kdl INTERFACE ${orocos_kdl_LIBRARIES})
find_package(ompl 1.5 REQUIRED)
find_package(TBB REQUIRED)

# OMPL exports variables, not a target. Its library list also names a bare "ode" and the Boost
# development libraries, which libompl.so already links itself: keep only libompl.
add_library(coactive_ompl INTERFACE)
set(coactive_ompl_libraries ${OMPL_LIBRARIES})
list(FILTER coactive_ompl_libraries INCLUDE REGEX "libompl")
target_include_directories(coactive_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(coactive_ompl INTERFACE ${coactive_ompl_libraries})

# The server's store and HTTP front end.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# SHA-256 of participants' keys (libcrypto).
find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
# The PostgreSQL store (libpqxx, which brings libpq).
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)

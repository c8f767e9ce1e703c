# The API reference: Doxygen over the public headers (include/coactive), HTML into
# <build>/api/html. `cmake --build build --target api_docs`; the api_reference test builds it
# and fails on any Doxygen warning (a @param naming no parameter, a broken reference, ...).
find_package(Doxygen)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME "coactive")
  set(DOXYGEN_PROJECT_BRIEF "Learning preferences for manipulation from coactive feedback")
  set(DOXYGEN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/api)
  set(DOXYGEN_GENERATE_HTML YES)
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_EXTRACT_ALL NO)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED NO)
  set(DOXYGEN_WARN_IF_INCOMPLETE_DOC NO)
  set(DOXYGEN_WARN_AS_ERROR NO)
  set(DOXYGEN_WARN_LOGFILE ${PROJECT_BINARY_DIR}/api/warnings.log)
  set(DOXYGEN_FULL_PATH_NAMES YES)
  set(DOXYGEN_STRIP_FROM_PATH ${PROJECT_SOURCE_DIR}/include)
  set(DOXYGEN_STRIP_FROM_INC_PATH ${PROJECT_SOURCE_DIR}/include)
  set(DOXYGEN_QUIET YES)
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${PROJECT_SOURCE_DIR}/docs/install.md)
  doxygen_add_docs(api_docs ${PROJECT_SOURCE_DIR}/include/coactive ${PROJECT_SOURCE_DIR}/docs/install.md
                   COMMENT "API reference (Doxygen) into ${PROJECT_BINARY_DIR}/api/html")
endif()

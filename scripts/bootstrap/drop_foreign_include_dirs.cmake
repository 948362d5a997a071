# Included by the bootstrap as CMAKE_PROJECT_INCLUDE when wheelleg_msgs is built against
# the ROS 2 Jazzy wheels from PyPI (no ROS install). Those wheels' exported CMake targets
# name the Python include directory of the machine they were built on
# (/opt/python/cp311-cp311/include/python3.11), which does not exist here, and CMake
# refuses to generate. At the end of configuration this drops every include directory
# that does not exist from the imported targets. A regular ROS install never needs this.
function(wheelleg_drop_missing_include_dirs)
  get_directory_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_kept "")
    set(_changed FALSE)
    foreach(_dir IN LISTS _dirs)
      if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
        list(APPEND _kept "${_dir}")
      else()
        set(_changed TRUE)
      endif()
    endforeach()
    if(_changed)
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL wheelleg_drop_missing_include_dirs)

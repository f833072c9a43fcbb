# Layering check, link half: writes the project's target graph for
# tests/lint/layering.py, which holds the layer table and does the checking.
#
# include(tests/lint/layering.cmake) from anywhere in the project: the dump is
# deferred to the end of the top-level CMakeLists.txt, when every target
# exists. Output: ${CMAKE_BINARY_DIR}/layering_targets.tsv, tab-separated:
#   target <name> <type> <source dir> <sources, ;-separated>
#   link   <name> <dependency target> <LINK_LIBRARIES|INTERFACE_LINK_LIBRARIES>
# Folders and sources are relative to CMAKE_SOURCE_DIR. Dependencies are real
# targets of this build (ALIAS resolved, $<LINK_ONLY:> and $<BUILD_INTERFACE:>
# unwrapped); imported targets (Eigen3::Eigen, Threads::Threads), plain
# libraries and flags are left out.
include_guard(GLOBAL)

function(_aarvis_layering_collect dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _aarvis_layering_collect("${sub}" more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(_aarvis_layering_rel path out)
  cmake_path(RELATIVE_PATH path BASE_DIRECTORY "${CMAKE_SOURCE_DIR}" OUTPUT_VARIABLE rel)
  set(${out} "${rel}" PARENT_SCOPE)
endfunction()

function(aarvis_layering_dump file)
  _aarvis_layering_collect("${CMAKE_SOURCE_DIR}" targets)
  set(kinds STATIC_LIBRARY SHARED_LIBRARY MODULE_LIBRARY OBJECT_LIBRARY INTERFACE_LIBRARY EXECUTABLE)
  set(lines "")
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(NOT type IN_LIST kinds)
      continue()
    endif()
    get_target_property(sdir ${t} SOURCE_DIR)
    _aarvis_layering_rel("${sdir}" rsdir)
    set(rsrcs "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(srcs ${t} SOURCES)
      foreach(s IN LISTS srcs)
        if(s MATCHES "^\\$<")
          continue()
        endif()
        if(NOT IS_ABSOLUTE "${s}")
          set(s "${sdir}/${s}")
        endif()
        cmake_path(NORMAL_PATH s)
        string(FIND "${s}" "${CMAKE_BINARY_DIR}/" in_build)
        if(in_build EQUAL 0)
          continue()  # generated
        endif()
        _aarvis_layering_rel("${s}" rs)
        list(APPEND rsrcs "${rs}")
      endforeach()
    endif()
    list(JOIN rsrcs ";" rsrcs_text)
    string(APPEND lines "target\t${t}\t${type}\t${rsdir}\t${rsrcs_text}\n")
    foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(deps ${t} ${prop})
      if(NOT deps)
        continue()
      endif()
      foreach(d IN LISTS deps)
        # Unwrap $<LINK_ONLY:x> (a static library's private dependency) and
        # $<BUILD_INTERFACE:x>; other generator expressions are left out.
        while(d MATCHES "^\\$<(LINK_ONLY|BUILD_INTERFACE):(.*)>$")
          set(d "${CMAKE_MATCH_2}")
        endwhile()
        if(d MATCHES "[$<>]" OR NOT TARGET "${d}")
          continue()
        endif()
        get_target_property(real "${d}" ALIASED_TARGET)
        if(real)
          set(d "${real}")
        endif()
        get_target_property(imported "${d}" IMPORTED)
        if(imported)
          continue()
        endif()
        string(APPEND lines "link\t${t}\t${d}\t${prop}\n")
      endforeach()
    endforeach()
  endforeach()
  file(WRITE "${file}" "${lines}")
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}"
               CALL aarvis_layering_dump "${CMAKE_BINARY_DIR}/layering_targets.tsv")

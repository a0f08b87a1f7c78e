# The module layering of docs/architecture.md, enforced: a module's headers (include/terrafit/<m>/) and sources
# (src/<m>/) may include "terrafit/<x>/..." only for x = m or a module m links (DEPENDS or PRIVATE_DEPENDS, and
# theirs, transitively). Every module sees the one public include folder, so the compiler alone would not catch
# it (issue 20: models/han2020.h included geometry, which models did not link).
#
# Top-level headers belong to a module: error.h and name_key.h to io (the base every module links), predict.h
# to predict. An include of a module that is not configured in this build (dem without OpenMP, say) is skipped:
# such includes sit behind that module's feature macro.
#
# Used two ways:
#   configure time: terrafit_check_layering(ROOT) after every module is added (the modules and their links are
#                   recorded by terrafit_add_module); a violation stops the configuration.
#   script mode:    cmake -DROOT=<tree> -DMODULES_FILE=<file> -P TerrafitLayering.cmake, the file holding one line
#                   "<module>: <dep> <dep> ..." per module (tests/layering checks the check on a small tree).

if(CMAKE_SCRIPT_MODE_FILE)
  cmake_minimum_required(VERSION 3.20)  # script mode has no project's policies (IN_LIST, CMP0057)
endif()
set(TERRAFIT_LAYERING_TOP_LEVEL "error=io;name_key=io;predict=predict")

# Every module reachable from `module` through the recorded links, itself included.
function(_terrafit_layering_closure module out)
  set(seen ${module})
  set(todo ${module})
  while(todo)
    list(POP_FRONT todo m)
    foreach(d IN LISTS TFL_DEPS_${m})
      if(NOT d IN_LIST seen)
        list(APPEND seen ${d})
        list(APPEND todo ${d})
      endif()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

# Sets `out` to one line per forbidden include ("src/models/x.cpp includes terrafit/geometry/foot.h, but models
# does not link geometry"); reads TFL_MODULES and TFL_DEPS_<m> from the caller.
function(terrafit_layering_violations root out)
  set(bad "")
  foreach(m IN LISTS TFL_MODULES)
    _terrafit_layering_closure(${m} allowed)
    file(GLOB_RECURSE files "${root}/include/terrafit/${m}/*.h" "${root}/src/${m}/*.h" "${root}/src/${m}/*.cpp")
    foreach(f IN LISTS files)
      file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"terrafit/")
      foreach(line IN LISTS lines)
        if(NOT line MATCHES "\"terrafit/([A-Za-z0-9_]+)(/|\\.h)")
          continue()
        endif()
        set(target "${CMAKE_MATCH_1}")
        if(CMAKE_MATCH_2 STREQUAL ".h")
          set(owner "")
          foreach(pair IN LISTS TERRAFIT_LAYERING_TOP_LEVEL)
            string(REPLACE "=" ";" kv "${pair}")
            list(GET kv 0 k)
            list(GET kv 1 v)
            if(k STREQUAL target)
              set(owner ${v})
            endif()
          endforeach()
          if(NOT owner)
            file(RELATIVE_PATH rel "${root}" "${f}")
            list(APPEND bad "${rel}: includes terrafit/${target}.h, a top-level header no module owns (cmake/TerrafitLayering.cmake)")
            continue()
          endif()
          set(target ${owner})
        endif()
        if(NOT target IN_LIST TFL_MODULES OR target IN_LIST allowed)
          continue()
        endif()
        file(RELATIVE_PATH rel "${root}" "${f}")
        string(STRIP "${line}" inc)
        list(APPEND bad "${rel}: ${inc}, but ${m} does not link ${target}")
      endforeach()
    endforeach()
  endforeach()
  set(${out} "${bad}" PARENT_SCOPE)
endfunction()

function(_terrafit_layering_report bad)
  if(bad)
    list(JOIN bad "\n  " text)
    message(FATAL_ERROR "module layering (docs/architecture.md) violated:\n  ${text}\n"
                        "Link the module in its terrafit_add_module(... DEPENDS ...) or move the code.")
  endif()
endfunction()

# Configure time: the modules recorded by terrafit_add_module.
function(terrafit_check_layering root)
  get_property(TFL_MODULES GLOBAL PROPERTY TERRAFIT_LAYERING_MODULES)
  foreach(m IN LISTS TFL_MODULES)
    get_property(TFL_DEPS_${m} GLOBAL PROPERTY TERRAFIT_LAYERING_DEPS_${m})
  endforeach()
  terrafit_layering_violations("${root}" bad)
  _terrafit_layering_report("${bad}")
  # The same table for script mode (tests/layering runs the check on the tree with it).
  set(table "")
  foreach(m IN LISTS TFL_MODULES)
    list(JOIN TFL_DEPS_${m} " " deps)
    string(APPEND table "${m}: ${deps}\n")
  endforeach()
  file(WRITE "${PROJECT_BINARY_DIR}/layering-modules.txt" "${table}")
endfunction()

if(CMAKE_SCRIPT_MODE_FILE AND CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  if(NOT DEFINED ROOT OR NOT DEFINED MODULES_FILE)
    message(FATAL_ERROR "usage: cmake -DROOT=<tree> -DMODULES_FILE=<file> -P TerrafitLayering.cmake")
  endif()
  file(STRINGS "${MODULES_FILE}" entries)
  set(TFL_MODULES "")
  foreach(e IN LISTS entries)
    if(NOT e MATCHES "^([A-Za-z0-9_]+):(.*)$")
      message(FATAL_ERROR "${MODULES_FILE}: expected '<module>: <deps>', found '${e}'")
    endif()
    set(m ${CMAKE_MATCH_1})
    string(STRIP "${CMAKE_MATCH_2}" deps)
    separate_arguments(deps)
    list(APPEND TFL_MODULES ${m})
    set(TFL_DEPS_${m} ${deps})
  endforeach()
  terrafit_layering_violations("${ROOT}" bad)
  _terrafit_layering_report("${bad}")
  message(STATUS "module layering: ${ROOT} keeps it")
endif()

# DESIGN §2: core knows nothing of storage/api/server; storage nothing of api/server/HTTP;
# api nothing of storage/server. Fails naming the file and the include that breaks the rule.
set(rules
  "core|storage/|api/|server/|tools/|sqlite3.h|httplib.h"
  "storage|api/|server/|tools/|httplib.h"
  "api|storage/|server/|tools/|sqlite3.h")
set(violations "")
foreach(rule IN LISTS rules)
  string(REPLACE "|" ";" parts "${rule}")
  list(POP_FRONT parts layer)
  file(GLOB_RECURSE files "${ROOT}/${layer}/*.hpp" "${ROOT}/${layer}/*.cpp" "${ROOT}/${layer}/*.in")
  foreach(f IN LISTS files)
    file(STRINGS "${f}" includes REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS includes)
      foreach(bad IN LISTS parts)
        string(FIND "${line}" "\"${bad}" pos_quoted)
        string(FIND "${line}" "<${bad}" pos_angle)
        if(NOT pos_quoted EQUAL -1 OR NOT pos_angle EQUAL -1)
          list(APPEND violations "${f}: ${line}")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()
if(violations)
  string(REPLACE ";" "\n" text "${violations}")
  message(FATAL_ERROR "layering violations (dependencies must point down, DESIGN §2):\n${text}")
endif()
message(STATUS "layering: ok")

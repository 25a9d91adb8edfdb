# The MCU rules for freestanding code, checked on the sources (the m4 cross build checks they compile).
add_test(NAME freestanding_rules COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(freestanding_rules PROPERTIES LABELS unit TIMEOUT 60)
# The checker must reject a fixture with forbidden headers, heap use and exceptions.
add_test(NAME freestanding_rules_reject_violations
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.sh ${CMAKE_CURRENT_SOURCE_DIR}/bad_fixture)
set_tests_properties(freestanding_rules_reject_violations PROPERTIES LABELS unit TIMEOUT 60
                     PASS_REGULAR_EXPRESSION "bad.hpp:2:.*<vector>.*bad.hpp:3:.*<iostream>.*bad.hpp:4:.*neither a focrt header.*bad.hpp:5:.*heap.*bad.hpp:6:.*exception")

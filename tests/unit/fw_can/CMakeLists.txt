focrt_add_gtest(NAME test_fw_can LABEL unit
                SOURCES register_handler_test.cpp console_test.cpp text_test.cpp flash_test.cpp frame_text_test.cpp
                        stream_flow_test.cpp
                        fdcanusb_test.cpp
                LIBS focrt::fw_can_host)

/* ISO C++ forbids calling main(); the reset handler reaches it through this C shim. */
int main(void);
int focrt_call_main(void);
int focrt_call_main(void) { return main(); }

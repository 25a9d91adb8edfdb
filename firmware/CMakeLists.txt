# firmware: see firmware/README.md

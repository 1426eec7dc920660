# angio-trace (foundation)

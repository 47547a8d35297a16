# CiA 402 over CAN (next)

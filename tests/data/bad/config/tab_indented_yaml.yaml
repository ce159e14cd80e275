knowledge:
	k_default: 4

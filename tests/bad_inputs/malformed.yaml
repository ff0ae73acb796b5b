perception: [1, 2

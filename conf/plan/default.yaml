episodes: 50

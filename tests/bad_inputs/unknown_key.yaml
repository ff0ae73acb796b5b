octomap: {resolutoin: 0.05}

octomap: {resolution: 0.02}
report: {width: 800}
octomap: {resolution: 0.05}
